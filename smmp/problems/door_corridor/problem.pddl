; Task layer of door_corridor in the AKR domain (domains/akr.pddl): push the door open.
; Names match scene.toml: object door, grasp handle, goal opened (closed is the door's
; initial state; it is not a motion goal).
(define (problem door-corridor)
  (:domain akr)
  (:objects
    robot - akr
    door - articulated
    handle - grasp
    closed opened - state)
  (:init
    (hand-empty robot)
    (grasp-of handle door)
    (in-state door closed)
    (allowed door opened)
    (reachable closed)
    (reachable opened))
  (:goal (in-state door opened)))
