(define (problem one-door-1) (:domain one-door)
  (:init (oneof (left-open) (right-open)))
  (:goal (through)))
