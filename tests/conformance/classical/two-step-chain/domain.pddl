(define (domain chain)
  (:predicates (a) (b) (c))
  (:action ab :precondition (a) :effect (and (b) (not (a))))
  (:action bc :precondition (b) :effect (c)))
