; A toss lands heads or tails; each has its own deterministic way to the goal.
(define (domain branches)
  (:requirements :non-deterministic)
  (:predicates (start) (heads) (tails) (done))
  (:action toss :precondition (start) :effect (and (not (start)) (oneof (heads) (tails))))
  (:action finish-heads :precondition (heads) :effect (done))
  (:action finish-tails :precondition (tails) :effect (done)))
