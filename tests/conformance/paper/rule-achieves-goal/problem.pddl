(define (problem ramification-1) (:domain ramification)
  (:init (ball-on-floor))
  (:goal (not (ball-on-floor))))
