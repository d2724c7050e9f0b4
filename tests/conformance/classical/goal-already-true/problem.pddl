(define (problem already-1) (:domain already)
  (:init (p))
  (:goal (p)))
