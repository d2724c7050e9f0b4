(define (problem busy-area-1) (:domain busy-area)
  (:init)
  (:goal (inside)))
