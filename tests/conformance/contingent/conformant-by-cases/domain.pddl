; A switch that works whichever way the hidden fuse is set.
(define (domain fuse)
  (:requirements :conditional-effects)
  (:predicates (fuse-a) (light))
  (:action flip
    :effect (and (when (fuse-a) (light)) (when (not (fuse-a)) (light)))))
