; An open door lets the noise in: a causal rule makes quiet impossible while it is open.
(define (domain noise)
  (:requirements :ramifications)
  (:predicates (door-open) (quiet))
  (:action open-door :effect (door-open))
  (:action hush :effect (quiet))
  (:rule noisy :parameters () :when (door-open) :then (not (quiet))))
