(define (domain d)
  (:requirements :typing)
  (:types robot location)
  (:predicates (at ?r - robot ?l - location))
  (:action go
    :parameters (?r - robto ?a ?b - location)
    :precondition (at ?r ?a)
    :effect (and (not (at ?r ?a)) (at ?r ?b))))
(define (problem p) (:domain d) (:objects r - robot a b - location) (:init (at r a)) (:goal (at r b)))
