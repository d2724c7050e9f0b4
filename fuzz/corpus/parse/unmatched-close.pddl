(define (domain d)
  (:predicates (at ?x)))
  )
(define (problem p) (:domain d) (:objects a) (:init) (:goal (at a)))
