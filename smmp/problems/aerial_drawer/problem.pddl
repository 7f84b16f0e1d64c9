; Task layer of aerial_drawer in the AKR domain (domains/akr.pddl): put the box into the
; nightstand's drawer. Names match scene.toml: objects nightstand (grasp handle, goal opened;
; closed is its initial state) and box (grasp top, goal in_drawer; on_table is its initial
; placement). The drawer's inside is reachable only once the drawer is opened.
(define (problem aerial-drawer)
  (:domain akr)
  (:objects
    robot - akr
    nightstand - articulated
    box - rigid
    handle top - grasp
    closed opened on_table in_drawer - state)
  (:init
    (hand-empty robot)
    (grasp-of handle nightstand)
    (in-state nightstand closed)
    (allowed nightstand opened)
    (reachable closed)
    (reachable opened)
    (opening opened)
    (grasp-of top box)
    (in-state box on_table)
    (placement on_table)
    (occupied on_table)
    (reachable on_table)
    (placement in_drawer)
    (allowed box in_drawer)
    (inside in_drawer nightstand))
  (:goal (in-state box in_drawer)))
