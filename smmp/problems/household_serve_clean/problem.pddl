; Task layer of household_serve_clean in the AKR domain (domains/akr.pddl): serve the drink
; from the fridge onto the desk in the bedroom, and clean up the trash that lies between
; the sofa and the coffee table. Names match scene.toml: objects fridge and bedroom_door
; (grasps fridge_handle and door_handle, goals opened and closed), drink (grasp side; goals on_kitchen_table and
; on_desk), broom (a tool, grasp broom_handle, goal on_bench), trash (grasp top with the gripper,
; grasp sweep with the broom's head; goals swept and in_trash_can). Initial states and
; placements that are no motion goal: in_fridge, under_sofa.
;
; Nothing here orders the actions. The task planner finds that the drink must be put down
; somewhere (the kitchen table): the fridge has to be closed before the bedroom door can be
; opened (their swings overlap), and a door is opened and closed with a free hand. It finds
; that the broom is needed (only its head reaches the trash), that the broom pulls the trash
; out onto the floor (a tip puts down only where it reaches), and that the broom goes back
; before the gripper picks the trash up.
(define (problem household-serve-clean)
  (:domain akr)
  (:objects
    robot - akr
    fridge bedroom_door - articulated
    drink trash - rigid
    broom - tool
    fridge_handle door_handle broom_handle side top sweep - grasp
    opened closed in_fridge on_kitchen_table on_desk on_bench under_sofa swept in_trash_can - state)
  (:init
    (hand-empty robot)
    ; the fridge and the bedroom door: opened with the gripper on their handles
    (grasp-of fridge_handle fridge)
    (grasp-of door_handle bedroom_door)
    (in-state fridge closed)
    (in-state bedroom_door closed)
    (allowed fridge opened) (allowed fridge closed)
    (allowed bedroom_door opened) (allowed bedroom_door closed)
    (reachable opened) (reachable closed)
    (opening opened)
    ; their swings overlap (scene.toml): one can be opened only while the other is closed
    (in-the-way fridge opened bedroom_door)
    (in-the-way bedroom_door opened fridge)
    ; the drink: in the fridge; the desk is in the bedroom, behind its door
    (grasp-of side drink)
    (in-state drink in_fridge)
    (inside in_fridge fridge)
    (inside on_desk bedroom_door)
    (allowed drink on_kitchen_table) (allowed drink on_desk)
    (placement in_fridge) (occupied in_fridge)
    (placement on_kitchen_table) (reachable on_kitchen_table)
    (placement on_desk)
    ; the broom: a tool lying on the bench
    (grasp-of broom_handle broom)
    (tool-handle broom_handle)
    (in-state broom on_bench)
    (allowed broom on_bench)
    (placement on_bench) (occupied on_bench) (reachable on_bench)
    ; the trash: between sofa and coffee table, where only the broom's head reaches
    (grasp-of top trash)
    (grasp-of sweep trash)
    (tip-grasp sweep)
    (in-state trash under_sofa)
    (placement under_sofa) (occupied under_sofa) (tip-reachable under_sofa)
    (allowed trash swept) (allowed trash in_trash_can)
    (placement swept) (reachable swept) (tip-reachable swept)
    (placement in_trash_can) (reachable in_trash_can))
  (:goal (and
    (in-state drink on_desk)
    (in-state trash in_trash_can)
    (in-state fridge closed)
    (in-state bedroom_door closed)
    (in-state broom on_bench))))
