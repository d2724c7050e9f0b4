(define (problem signals-1) (:domain signals)
  (:init)
  (:goal (and (signal-a) (signal-b))))
