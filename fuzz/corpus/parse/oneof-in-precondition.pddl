(define (domain d)
  (:requirements :non-deterministic)
  (:predicates (p) (q))
  (:action a
    :precondition (oneof (p) (q))
    :effect (p)))
(define (problem pr) (:domain d) (:init (q)) (:goal (p)))
