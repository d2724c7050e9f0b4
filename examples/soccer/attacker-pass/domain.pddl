; The attacker role of a robot that first passes the ball to a teammate (the paper's situation a):
; "robot 1 throws the ball towards robot 2"). The pass is a planned action whose outcome is
; observed: the ball may not reach the teammate (too short, deflected, intercepted by noise), and
; then the robot goes to the ball again. Who attacks next is the coordination's business.
(define (domain soccer-attacker-pass)
  (:requirements :strips :typing :negative-preconditions :non-deterministic :exogenous-events)
  (:types robot)
  (:predicates
    (ball-seen ?r - robot)
    (has-ball ?r - robot)
    (teammate-has-ball))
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
