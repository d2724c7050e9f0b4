; A short risky road and a longer safe one.
(define (domain detour)
  (:requirements :non-deterministic)
  (:predicates (at-a) (at-b) (at-c) (at-goal) (stuck))
  (:action shortcut
    :precondition (at-a)
    :effect (and (not (at-a)) (oneof (at-goal) (stuck))))
  (:action a-to-b :precondition (at-a) :effect (and (not (at-a)) (at-b)))
  (:action b-to-c :precondition (at-b) :effect (and (not (at-b)) (at-c)))
  (:action c-to-goal :precondition (at-c) :effect (and (not (at-c)) (at-goal))))
