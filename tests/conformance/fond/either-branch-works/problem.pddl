(define (problem branches-1) (:domain branches)
  (:init (start))
  (:goal (done)))
