(define (problem never-1) (:domain never)
  (:init (p))
  (:goal (goal-reached)))
