; Baseline for the two-defender experiment: the goalkeeper role without SenseFreeArea. The robot
; walks near the area and enters at once, whoever is inside; the simulator's referee catches it.
(define (domain soccer-goalkeeper-no-sensing)
  (:requirements :strips :typing :negative-preconditions :ramifications)
  (:types robot)
  (:predicates
    (near-area ?r - robot)
    (in-area ?r - robot)
    (at-goal-pos ?r - robot))

  (:rule at-goal-is-in-area
    :parameters (?r - robot)
    :when (at-goal-pos ?r) :then (in-area ?r))

  (:action go-near-area
    :parameters (?r - robot)
    :precondition (and (not (in-area ?r)) (not (near-area ?r)))
    :effect (near-area ?r))

  (:action enter-area
    :parameters (?r - robot)
    :precondition (near-area ?r)
    :effect (and (in-area ?r) (not (near-area ?r))))

  (:action go-to-goal-pos
    :parameters (?r - robot)
    :precondition (in-area ?r)
    :effect (at-goal-pos ?r)))
