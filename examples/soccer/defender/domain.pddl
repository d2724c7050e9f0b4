; The soccer field-defender role (a third robot): stand between the ball and the own goal, outside
; the goal area, so that the goalkeeper is the only defender in it. Leaving the area first is a
; no-op for a robot already outside.
; Concurrency: walking uses the robot's legs, tracking the ball its head (the camera's pan), so
; the planner puts `track-ball` in the same step as the walk to the defence position (the
; executor runs both behaviours together); two walks share the legs and never do. (The domain
; has one robot, `me`: resources are names, not `(legs ?r)`, which would also share `?r`.)
(define (domain soccer-defender)
  (:requirements :strips :typing :negative-preconditions :concurrency :constraints)
  (:types robot)
  (:predicates
    (in-area ?r - robot)
    (area-free)
    (at-defence-pos ?r - robot)
    (ball-seen ?r - robot))

  ; The two-defender rule (as in the goalkeeper's domain): while this robot is in its goal
  ; area, no teammate is. Whether the area is free of teammates is not this robot's doing and
  ; nothing here senses it: it is non-inertial, and a step that may put the robot in the area
  ; is never taken (it would need `(area-free)` known).
  (:non-inertial (area-free))
  (:constraints (always (forall (?r - robot) (imply (in-area ?r) (area-free)))))


  (:action leave-area
    :parameters (?r - robot)
    :precondition (and)
    :effect (not (in-area ?r))
    :resources (legs))

  (:action go-to-defence-pos
    :parameters (?r - robot)
    :precondition (not (in-area ?r))
    :effect (at-defence-pos ?r)
    :resources (legs))

  (:action track-ball
    :parameters (?r - robot)
    :precondition (and)
    :effect (ball-seen ?r)
    :resources (head)))
