; A small household task in domains/akr.pddl: fetch a drink from the fridge, put it on the
; desk in the bedroom, sweep the trash from under the bed with the broom into the trash
; can, close everything and return the broom and the robot.
(define (problem akr-household)
  (:domain akr)
  (:objects
    robot - akr
    fridge bedroom-door - articulated
    drink trash - rigid
    broom - tool
    fridge-handle door-handle drink-grasp trash-grasp trash-push broom-handle - grasp
    opened closed in-fridge on-desk on-counter under-bed on-floor in-trash-can broom-rack - state
    home - pose)
  (:init
    (akr-at robot home) (hand-empty robot)
    (grasp-of fridge-handle fridge) (grasp-of door-handle bedroom-door)
    (grasp-of drink-grasp drink) (grasp-of trash-grasp trash) (grasp-of trash-push trash)
    (grasp-of broom-handle broom)
    (tip-grasp trash-push) (tool-handle broom-handle)
    (in-state fridge closed) (in-state bedroom-door closed)
    (in-state drink in-fridge) (in-state trash under-bed) (in-state broom broom-rack)
    (allowed fridge opened) (allowed fridge closed)
    (allowed bedroom-door opened) (allowed bedroom-door closed)
    (allowed drink on-desk) (allowed drink on-counter)
    (allowed trash on-floor) (allowed trash in-trash-can)
    (allowed broom broom-rack) (allowed broom on-floor)
    (placement in-fridge) (placement on-desk) (placement on-counter) (placement under-bed)
    (placement on-floor) (placement in-trash-can) (placement broom-rack)
    (occupied in-fridge) (occupied under-bed) (occupied broom-rack)
    (reachable opened) (reachable closed) (reachable on-counter) (reachable on-floor)
    (reachable in-trash-can) (reachable broom-rack)
    (tip-reachable under-bed) (tip-reachable on-floor)
    (inside in-fridge fridge) (inside on-desk bedroom-door)
    (opening opened))
  (:goal (and
    (in-state drink on-desk)
    (in-state trash in-trash-can)
    (in-state fridge closed)
    (in-state bedroom-door closed)
    (in-state broom broom-rack)
    (akr-at robot home))))
