; A move that may leave the robot where it was; trying again may work.
(define (domain retry)
  (:requirements :non-deterministic)
  (:predicates (at-start) (at-goal))
  (:action move
    :precondition (at-start)
    :effect (oneof (and (at-goal) (not (at-start))) (and))))
