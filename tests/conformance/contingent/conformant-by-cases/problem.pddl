(define (problem fuse-1) (:domain fuse)
  (:init (unknown (fuse-a)))
  (:goal (light)))
