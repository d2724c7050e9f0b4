; The robot that becomes attacker with the ball in front of it, and a teammate to pass to.
(define (problem pass-to-teammate)
  (:domain soccer-attacker-pass)
  (:objects me - robot)
  (:init (unknown (ball-seen me)) (unknown (has-ball me)))
  (:goal (teammate-has-ball)))
