(define (domain d)
  (:predicates (at ?x))
  (:action go
    :parameters (?x)
    :precondition (and (at ?x)
    :effect (not (at ?x))))
