; The attacker role of a robot that first passes the ball to a teammate (the paper's situation a):
; "robot 1 throws the ball towards robot 2"). The pass is a planned action whose outcome is
; observed: the ball may not reach the teammate (too short, deflected, intercepted by noise), and
; then the robot goes to the ball again. Who attacks next is the coordination's business.
(define (domain soccer-attacker-pass)
  (:requirements :strips :typing :negative-preconditions :non-deterministic :exogenous-events :constraints)
  (:types robot)
  (:predicates
    (in-area ?r - robot)
    (area-free)
    (ball-seen ?r - robot)
    (has-ball ?r - robot)
    (teammate-has-ball))

  ; The two-defender rule (as in the goalkeeper's domain): while this robot is in its goal
  ; area, no teammate is. Whether the area is free of teammates is not this robot's doing and
  ; nothing here senses it: it is non-inertial, and a step that may put the robot in the area
  ; is never taken (it would need `(area-free)` known).
  (:non-inertial (area-free))
  (:constraints (always (forall (?r - robot) (imply (in-area ?r) (area-free)))))

  ; Whether the ball is at the robot's feet changes with every touch: known only right after
  ; reaching the ball.
  (:non-inertial (has-ball ?r))

  (:action look-for-ball
    :parameters (?r - robot)
    :precondition (and)
    :effect (ball-seen ?r))

  (:action go-to-ball
    :parameters (?r - robot)
    :precondition (ball-seen ?r)
    :effect (has-ball ?r))

  (:action pass-to-teammate
    :parameters (?r - robot)
    :precondition (has-ball ?r)
    :effect (oneof (teammate-has-ball) (and)))

  ; Exogenous: someone else (an opponent, the referee's hand) moves the ball away from the robot.
  (:event ball-pushed
    :parameters (?r - robot)
    :precondition (has-ball ?r)
    :effect (not (has-ball ?r))))
