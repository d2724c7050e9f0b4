(define (domain shortcut)
  (:requirements :typing :non-deterministic :negative-preconditions)
  (:types cell crate gull)
  (:predicates (robot-at ?c - cell) (next ?a ?b - cell) (crate-at ?k - crate ?c - cell)
               (free ?c - cell) (side ?c ?s - cell) (water ?a ?b - cell) (alive)
               (switch-at ?c - cell) (on ?c - cell) (gull-at ?g - gull ?c - cell))
  (:action fly
    :parameters (?g - gull ?from ?to - cell)
    :precondition (and (gull-at ?g ?from) (next ?from ?to))
    :effect (and (not (gull-at ?g ?from)) (gull-at ?g ?to)))
  (:action press
    :parameters (?c - cell)
    :precondition (and (alive) (robot-at ?c) (switch-at ?c))
    :effect (on ?c))
  (:action walk
    :parameters (?from ?to - cell)
    :precondition (and (alive) (robot-at ?from) (next ?from ?to) (free ?to))
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action push-aside
    :parameters (?k - crate ?from ?c ?s - cell)
    :precondition (and (alive) (robot-at ?from) (next ?from ?c) (crate-at ?k ?c) (side ?c ?s) (free ?s))
    :effect (oneof (and (not (crate-at ?k ?c)) (crate-at ?k ?s) (free ?c) (not (free ?s)))
                   (and)))
  (:action swim
    :parameters (?from ?to - cell)
    :precondition (and (alive) (robot-at ?from) (water ?from ?to))
    :effect (oneof (and (not (robot-at ?from)) (robot-at ?to))
                   (and (not (alive)) (not (robot-at ?from))))))
