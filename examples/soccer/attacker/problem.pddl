; The robot the coordination module just made attacker, wherever it is.
(define (problem become-attacker)
  (:domain soccer-attacker)
  (:objects me - robot)
  (:init (unknown (in-area me)) (unknown (ball-seen me)) (unknown (has-ball me)))
  (:goal (ball-advanced)))
