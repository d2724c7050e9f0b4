(define (domain d)
  (:predicates (at ?r ?l))
  (:action go
    :parameters (?r ?a ?b)
    :precondition (at ?r)
    :effect (and (not (at ?r ?a)) (at ?r ?b))))
(define (problem p) (:domain d) (:objects r a b) (:init (at r a)) (:goal (at r b)))
