; The same signals, raised with one arm: the two actions cannot share a step.
(define (domain one-arm)
  (:requirements :concurrency)
  (:predicates (signal-a) (signal-b))
  (:non-inertial (signal-a) (signal-b))
  (:action raise-a :effect (signal-a) :resources (arm))
  (:action raise-b :effect (signal-b) :resources (arm)))
