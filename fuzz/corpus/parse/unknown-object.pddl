(define (domain d)
  (:predicates (at ?x))
  (:action go :parameters (?x) :precondition (at ?x) :effect (not (at ?x))))
(define (problem p) (:domain d) (:objects a b) (:init (at a)) (:goal (at c)))
