(define (domain soccer)
  (:predicates (has-ball ?r) (at ?r ?l))
  (:action kick
    :parameters (?r ?l)
    :precondition (at ?r ?l)
    :effect (not (holding ?r))))
(define (problem p) (:domain soccer) (:objects r1 l1) (:init (at r1 l1)) (:goal (has-ball r1)))
