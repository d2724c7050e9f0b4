; The soccer attacker role: find the ball, reach it, push it towards the opponent goal. A push
; sends the ball away from the robot; it may not go far enough (it stops short, a robot deflects
; it): then the robot goes to the ball again.
; Pushing carries the robot out of its own goal area (the goalkeeper clearing the ball).
(define (domain soccer-attacker)
  (:requirements :strips :typing :negative-preconditions :non-deterministic :exogenous-events :constraints)
  (:types robot)
  (:predicates
    (in-area ?r - robot)
    (area-free)
    (ball-seen ?r - robot)
    (has-ball ?r - robot)
    (ball-advanced))

  ; The two-defender rule (as in the goalkeeper's domain): while this robot is in its goal
  ; area, no teammate is. Whether the area is free of teammates is not this robot's doing and
  ; nothing here senses it: it is non-inertial, and a step that may put the robot in the area
  ; is never taken (it would need `(area-free)` known).
  (:non-inertial (area-free))
  (:constraints (always (forall (?r - robot) (imply (in-area ?r) (area-free)))))

  ; Whether the ball is at the robot's feet changes with every push and every touch by others:
  ; known only right after reaching the ball.
  (:non-inertial (has-ball ?r))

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
                 (oneof (ball-advanced) (and))))

  ; Exogenous: someone else (an opponent, the referee's hand) moves the ball away from the robot.
  (:event ball-pushed
    :parameters (?r - robot)
    :precondition (has-ball ?r)
    :effect (not (has-ball ?r))))
