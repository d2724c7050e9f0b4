(define (domain never)
  (:predicates (p) (goal-reached))
  (:action toggle :precondition (p) :effect (not (p)))
  (:action untoggle :precondition (not (p)) :effect (p)))
