; The robot that becomes attacker with the ball in front of it, and a teammate to pass to.
(define (problem pass-to-teammate)
  (:domain soccer-attacker-pass)
  (:objects me - robot)
  ; The two-defender rule held when the role was given: if this robot is in its area, no
  ; teammate is (the planner must know that every initial world respects the rule).
  (:init (unknown (in-area me)) (unknown (ball-seen me)) (unknown (has-ball me))
         (or (not (in-area me)) (area-free)))
  (:goal (teammate-has-ball)))
