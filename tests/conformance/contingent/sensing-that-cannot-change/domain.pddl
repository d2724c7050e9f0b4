; The area is free or not, for good; looking again does not change it.
(define (domain fixed-area)
  (:requirements :sensing)
  (:predicates (area-free) (inside))
  (:action look :observe (area-free))
  (:action enter :precondition (area-free) :effect (inside)))
