; A small kitchen task in domains/separated.pddl: open the fridge, move the drink to the
; counter, close the fridge.
(define (problem separated-kitchen)
  (:domain separated)
  (:objects
    robot - mobile-robot
    fridge - articulated
    drink - rigid
    fridge-handle drink-grasp - grasp
    opened closed in-fridge on-counter - state
    home at-fridge at-counter - base-pose)
  (:init
    (base-at robot home) (hand-empty robot)
    (fixed-in-scene fridge)
    (grasp-of fridge-handle fridge) (grasp-of drink-grasp drink)
    (in-state fridge closed) (in-state drink in-fridge)
    (allowed fridge opened) (allowed fridge closed) (allowed drink on-counter)
    (placement in-fridge) (placement on-counter) (occupied in-fridge)
    (reachable-from opened at-fridge) (reachable-from closed at-fridge)
    (reachable-from in-fridge at-fridge) (reachable-from on-counter at-counter)
    (inside in-fridge fridge) (enclosed in-fridge) (opening opened))
  (:goal (and (in-state drink on-counter) (in-state fridge closed))))
