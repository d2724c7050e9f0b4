(define (problem become-defender)
  (:domain soccer-defender)
  (:objects me - robot)
  ; The two-defender rule held when the role was given: if this robot is in its area, no
  ; teammate is (the planner must know that every initial world respects the rule).
  (:init (unknown (in-area me)) (unknown (ball-seen me))
         (or (not (in-area me)) (area-free)))
  (:goal (and (at-defence-pos me) (ball-seen me))))
