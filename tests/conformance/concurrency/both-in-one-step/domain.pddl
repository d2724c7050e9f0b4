; Two signals that only last one step: both must be raised in the same step.
(define (domain signals)
  (:requirements :concurrency)
  (:predicates (signal-a) (signal-b))
  (:non-inertial (signal-a) (signal-b))
  (:action raise-a :effect (signal-a))
  (:action raise-b :effect (signal-b)))
