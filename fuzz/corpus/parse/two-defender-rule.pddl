; The paper's coordination example: robot 2 may enter the goal area only once it is free.
(define (domain soccer)
  (:requirements :strips :typing :sensing :concurrency :ramifications :exogenous-events)
  (:types robot)
  (:constants area)
  (:predicates (in-area ?r - robot) (area-free) (at-defense ?r - robot) (ball-seen ?r - robot))
  (:non-inertial (area-free) (ball-seen ?r))
  (:rule occupied
    :parameters (?r - robot)
    :when (in-area ?r)
    :then (not (area-free)))
  (:event robot-leaves
    :parameters (?r - robot)
    :precondition (in-area ?r)
    :effect (not (in-area ?r)))
  (:action sense-free-area
    :parameters (?r - robot)
    :observe (area-free)
    :resources (head))
  (:action enter-area
    :parameters (?r - robot)
    :precondition (and (area-free) (not (in-area ?r)))
    :effect (and (in-area ?r) (at-defense ?r))
    :resources (legs ?r)))
(define (problem exchange)
  (:domain soccer)
  (:objects r2 - robot)
  (:init)
  (:goal (at-defense r2)))
