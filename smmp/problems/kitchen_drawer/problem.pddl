; Task layer of kitchen_drawer in the AKR domain (domains/akr.pddl): pull the drawer out.
; Names match scene.toml: object drawer, grasp handle, goal opened (closed is the drawer's
; initial state; it is not a motion goal).
(define (problem kitchen-drawer)
  (:domain akr)
  (:objects
    robot - akr
    drawer - articulated
    handle - grasp
    closed opened - state)
  (:init
    (hand-empty robot)
    (grasp-of handle drawer)
    (in-state drawer closed)
    (allowed drawer opened)
    (reachable closed)
    (reachable opened))
  (:goal (in-state drawer opened)))
