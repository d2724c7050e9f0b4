; `sometime` asks that some state of the run satisfies the formula: not supported, so the input
; is rejected (ignoring it would return plans that never visit d1).
(define (domain detour)
  (:requirements :strips :negative-preconditions :constraints)
  (:predicates (at ?c) (adj ?a ?b) (forbidden ?c))
  (:constraints (and (always (forall (?c) (imply (forbidden ?c) (not (at ?c)))))
                     (sometime (at d1))))
  (:action move :parameters (?a ?b)
    :precondition (and (at ?a) (adj ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))
