(define (problem gamble-1) (:domain gamble)
  (:init (ready))
  (:goal (won)))
