(define (domain d)
  (:predicates (at ?x) (clear ?x))
  (:action go
    :parameters (?x)
    :precondition (and (at ?x) (clear ?y))
    :effect (not (at ?x))))
(define (problem p) (:domain d) (:objects a) (:init (at a)) (:goal (not (at a))))
