(define (problem retry-1) (:domain retry)
  (:init (at-start))
  (:goal (at-goal)))
