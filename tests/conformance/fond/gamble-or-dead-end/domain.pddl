; One action: it wins, or it breaks the robot for good.
(define (domain gamble)
  (:requirements :non-deterministic)
  (:predicates (ready) (won) (broken))
  (:action gamble
    :precondition (ready)
    :effect (and (not (ready)) (oneof (won) (broken)))))
