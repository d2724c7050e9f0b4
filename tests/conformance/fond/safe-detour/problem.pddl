(define (problem detour-1) (:domain detour)
  (:init (at-a))
  (:goal (at-goal)))
