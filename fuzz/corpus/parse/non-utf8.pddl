(define (domain d)
  (:predicates (café ?x)))
