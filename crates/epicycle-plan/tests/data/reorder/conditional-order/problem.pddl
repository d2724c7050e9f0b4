(define (problem p) (:domain d) (:init (p)) (:goal (goal)))
