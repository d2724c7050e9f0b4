; Exactly one of two doors is open; looking at the left one tells about both.
(define (domain one-door)
  (:requirements :sensing)
  (:predicates (left-open) (right-open) (through))
  (:action look-left :observe (left-open))
  (:action go-left :precondition (left-open) :effect (through))
  (:action go-right :precondition (right-open) :effect (through)))
