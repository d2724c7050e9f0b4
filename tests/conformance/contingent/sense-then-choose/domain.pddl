; Which door is open is unknown; looking tells.
(define (domain doors)
  (:requirements :sensing)
  (:predicates (left-open) (through))
  (:action look :observe (left-open))
  (:action go-left :precondition (left-open) :effect (through))
  (:action go-right :precondition (not (left-open)) :effect (through)))
