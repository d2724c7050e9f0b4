; Written for issue #20: (r) is reachable only through a `when` whose condition (q) a later
; action makes true; an order-dependent reachability analysis called this unsolvable.
(define (domain d)
  (:requirements :non-deterministic :conditional-effects)
  (:predicates (p) (q) (r) (goal))
  (:action use :precondition (p) :effect (when (q) (r)))
  (:action make :precondition (p) :effect (oneof (q) (and)))
  (:action finish :precondition (r) :effect (goal)))
