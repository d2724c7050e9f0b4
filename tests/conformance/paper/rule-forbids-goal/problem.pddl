(define (problem noise-1) (:domain noise)
  (:init (quiet))
  (:goal (and (door-open) (quiet))))
