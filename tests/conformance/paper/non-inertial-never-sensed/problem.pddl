(define (problem unseen-area-1) (:domain unseen-area)
  (:init)
  (:goal (inside)))
