; The same area without a way to look at it.
(define (domain unseen-area)
  (:predicates (area-free) (inside))
  (:non-inertial (area-free))
  (:action wait :effect (and))
  (:action enter :precondition (area-free) :effect (inside)))
