; A strong contingent example in the style of medpks: the patient has exactly one of a few
; illnesses; a test reveals whether it is a given one; the right treatment cures. Illnesses do
; not change, so no loop could help: the plan is a tree that tests until it knows.
(define (domain diagnosis)
  (:requirements :strips :typing :negative-preconditions)
  (:types illness)
  (:predicates (ill ?i - illness) (tested ?i - illness) (cured))

  (:action test
    :parameters (?i - illness)
    :precondition (and (not (cured)) (not (tested ?i)))
    :effect (tested ?i)
    :observe (ill ?i))

  (:action treat
    :parameters (?i - illness)
    :precondition (ill ?i)
    :effect (cured)))
