(define (problem rolling-ball-1) (:domain rolling-ball)
  (:init)
  (:goal (scored)))
