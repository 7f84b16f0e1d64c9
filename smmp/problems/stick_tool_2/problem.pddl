; Task layer of stick_tool_2 in the AKR domain (domains/akr.pddl): pick up the stick by its
; handle, then bring its tip to the target in front of the red cube. Names match scene.toml:
; object stick (a tool), grasp handle, goal at_target (on_stand is the stick's initial
; placement; it is not a motion goal). scene.toml pins the same two actions.
(define (problem stick-tool-2)
  (:domain akr)
  (:objects
    robot - akr
    stick - tool
    handle - grasp
    on_stand at_target - state)
  (:init
    (hand-empty robot)
    (grasp-of handle stick)
    (tool-handle handle)
    (in-state stick on_stand)
    (allowed stick at_target)
    (reachable on_stand)
    (reachable at_target))
  (:goal (in-state stick at_target)))
