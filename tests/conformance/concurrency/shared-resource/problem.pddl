(define (problem one-arm-1) (:domain one-arm)
  (:init)
  (:goal (and (signal-a) (signal-b))))
