; The paper's goalkeeper in miniature: whether the area is free changes by itself.
(define (domain busy-area)
  (:requirements :sensing)
  (:predicates (area-free) (inside))
  (:non-inertial (area-free))
  (:action look :observe (area-free))
  (:action enter :precondition (area-free) :effect (inside)))
