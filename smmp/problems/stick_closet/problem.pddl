; Task layer of stick_closet in the AKR domain (domains/akr.pddl): shut the wardrobe's top
; door with the pole, and leave the pole where it was. Names match scene.toml: objects pole
; (a tool, grasp handle) and upper_door (grasp push, made with the pole's tip), goals
; closed and on_table (ajar is the door's initial state; it is not a motion goal). The door
; is out of the gripper's reach: only the pole's tip reaches its states.
(define (problem stick-closet)
  (:domain akr)
  (:objects
    robot - akr
    pole - tool
    upper_door - articulated
    handle push - grasp
    on_table ajar closed - state)
  (:init
    (hand-empty robot)
    (grasp-of handle pole)
    (tool-handle handle)
    (grasp-of push upper_door)
    (tip-grasp push)
    (in-state pole on_table)
    (allowed pole on_table)
    (placement on_table)
    (occupied on_table)
    (reachable on_table)
    (in-state upper_door ajar)
    (allowed upper_door closed)
    (tip-reachable ajar)
    (tip-reachable closed))
  (:goal (and (in-state upper_door closed) (in-state pole on_table))))
