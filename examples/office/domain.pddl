; The office robot of the TINO papers (De Giacomo et al.): two doors lead into the room; people
; open and close them, so a door's state is non-inertial and must be sensed before crossing.
; If both are closed the robot goes back and senses again: a strong cyclic plan.
(define (domain office)
  (:requirements :strips :typing :sensing)
  (:types location door)
  (:predicates
    (at ?l - location)
    (connected ?a ?b - location)
    (door-between ?d - door ?a ?b - location)
    (open ?d - door))
  (:non-inertial (open ?d))

  (:action goto
    :parameters (?a ?b - location)
    :precondition (and (at ?a) (connected ?a ?b))
    :effect (and (at ?b) (not (at ?a))))

  (:action sense-door
    :parameters (?d - door ?a ?b - location)
    :precondition (and (at ?a) (door-between ?d ?a ?b))
    :observe (open ?d))

  (:action cross
    :parameters (?d - door ?a ?b - location)
    :precondition (and (at ?a) (door-between ?d ?a ?b) (open ?d))
    :effect (and (at ?b) (not (at ?a)))))
