(define (problem chain-1) (:domain chain)
  (:init (a))
  (:goal (and (c) (not (a)))))
