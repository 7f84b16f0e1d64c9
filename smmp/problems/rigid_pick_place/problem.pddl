; Task layer of rigid_pick_place in the AKR domain (domains/akr.pddl): carry the box from
; table_a to table_b. Names match scene.toml: object box, grasp top, goal on_table_b
; (on_table_a is the box's initial placement; it is not a motion goal).
(define (problem rigid-pick-place)
  (:domain akr)
  (:objects
    robot - akr
    box - rigid
    top - grasp
    on_table_a on_table_b - state)
  (:init
    (hand-empty robot)
    (grasp-of top box)
    (in-state box on_table_a)
    (allowed box on_table_b)
    (placement on_table_a)
    (placement on_table_b)
    (occupied on_table_a)
    (reachable on_table_a)
    (reachable on_table_b))
  (:goal (in-state box on_table_b)))
