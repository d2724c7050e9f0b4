(define (problem blind-doors-1) (:domain blind-doors)
  (:init (unknown (left-open)))
  (:goal (through)))
