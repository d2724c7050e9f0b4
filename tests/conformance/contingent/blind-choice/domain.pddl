; The same doors without a way to look.
(define (domain blind-doors)
  (:predicates (left-open) (through))
  (:action go-left :precondition (left-open) :effect (through))
  (:action go-right :precondition (not (left-open)) :effect (through)))
