(define (problem doors-1) (:domain doors)
  (:init (unknown (left-open)))
  (:goal (through)))
