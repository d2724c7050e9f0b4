(define (problem unknown-1) (:domain detour)
  (:objects s x g)
  (:init (at s) (unknown (forbidden x)) (adj s x) (adj x g))
  (:goal (at g)))
