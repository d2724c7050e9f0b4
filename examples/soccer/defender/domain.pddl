; The soccer field-defender role (a third robot): stand between the ball and the own goal, outside
; the goal area, so that the goalkeeper is the only defender in it. Leaving the area first is a
; no-op for a robot already outside.
(define (domain soccer-defender)
  (:requirements :strips :typing :negative-preconditions)
  (:types robot)
  (:predicates
    (in-area ?r - robot)
    (at-defence-pos ?r - robot))

  (:action leave-area
    :parameters (?r - robot)
    :precondition (and)
    :effect (not (in-area ?r)))

  (:action go-to-defence-pos
    :parameters (?r - robot)
    :precondition (not (in-area ?r))
    :effect (at-defence-pos ?r)))
