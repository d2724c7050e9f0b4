(define (problem fixed-area-1) (:domain fixed-area)
  (:init (unknown (area-free)))
  (:goal (inside)))
