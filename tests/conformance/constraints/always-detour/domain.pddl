; The short way (cut) reaches the goal but crosses the forbidden cell; the detour does not.
(define (domain detour)
  (:requirements :strips :negative-preconditions :constraints)
  (:predicates (at ?c) (adj ?a ?b) (forbidden ?c))
  (:constraints (always (forall (?c) (imply (forbidden ?c) (not (at ?c))))))
  (:action move :parameters (?a ?b)
    :precondition (and (at ?a) (adj ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))
