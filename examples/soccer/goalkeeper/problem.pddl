; The robot the coordination module just made goalkeeper, outside the area.
(define (problem become-goalkeeper)
  (:domain soccer-goalkeeper)
  (:objects me - robot)
  (:init (unknown (area-free)))
  (:goal (at-goal-pos me)))
