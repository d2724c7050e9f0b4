(define (problem rain-1) (:domain rain)
  (:init (unknown (raining)) (unknown (wet)))
  (:goal (umbrella-up)))
