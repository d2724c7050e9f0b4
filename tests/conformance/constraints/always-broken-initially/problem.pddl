(define (problem broken-1) (:domain detour)
  (:objects s x g)
  (:init (at x) (forbidden x) (adj x g) (adj s g))
  (:goal (at g)))
