; Picking the ball up is what takes it off the floor: a causal rule, not the action, says so.
(define (domain ramification)
  (:requirements :ramifications)
  (:predicates (holding) (ball-on-floor))
  (:action pick-up :precondition (ball-on-floor) :effect (holding))
  (:rule lifted :parameters () :when (holding) :then (not (ball-on-floor))))
