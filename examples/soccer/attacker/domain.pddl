; The soccer attacker role: find the ball, reach it, push it towards the opponent goal. A push
; may lose the ball (it rolls away, a robot deflects it): then the robot goes to the ball again.
; Pushing carries the robot out of its own goal area (the goalkeeper clearing the ball).
(define (domain soccer-attacker)
  (:requirements :strips :typing :negative-preconditions :non-deterministic)
  (:types robot)
  (:predicates
    (in-area ?r - robot)
    (ball-seen ?r - robot)
    (has-ball ?r - robot)
    (ball-advanced))

  (:action look-for-ball
    :parameters (?r - robot)
    :precondition (and)
    :effect (ball-seen ?r))

  (:action go-to-ball
    :parameters (?r - robot)
    :precondition (ball-seen ?r)
    :effect (has-ball ?r))

  (:action push-ball-to-goal
    :parameters (?r - robot)
    :precondition (has-ball ?r)
    :effect (and (not (in-area ?r))
                 (oneof (ball-advanced) (not (has-ball ?r))))))
