(define (domain already)
  (:predicates (p) (q))
  (:action make-q :effect (q)))
