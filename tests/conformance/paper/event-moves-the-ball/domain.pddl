; Others move the ball in and out of reach: exogenous events.
(define (domain rolling-ball)
  (:requirements :sensing :exogenous-events)
  (:predicates (ball-near) (scored))
  (:action look :observe (ball-near))
  (:action kick :precondition (ball-near) :effect (scored))
  (:event ball-arrives :parameters () :precondition (not (ball-near)) :effect (ball-near))
  (:event ball-leaves :parameters () :precondition (ball-near) :effect (not (ball-near))))
