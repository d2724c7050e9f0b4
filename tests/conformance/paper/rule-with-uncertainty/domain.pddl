; Rain makes the ground wet; nothing tells whether it rains.
(define (domain rain)
  (:requirements :ramifications)
  (:predicates (raining) (wet) (umbrella-up))
  (:action raise-umbrella :precondition (raining) :effect (umbrella-up))
  (:rule soaked :parameters () :when (raining) :then (wet)))
