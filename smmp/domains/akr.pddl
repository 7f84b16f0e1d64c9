; The AKR domain of smmp: sequential mobile manipulation with three actions.
;
; The mobile base, the arm and the object being manipulated form one augmented kinematic
; representation (AKR). An action changes the AKR's structure, not just a symbolic fact:
;
;   goto-akr  ?r ?from ?to        move the whole AKR between two configurations: named
;                                 poses, or where the last action left it (pure navigation;
;                                 nothing is attached)
;   pick-akr  ?r ?o ?g ?s         attach object ?o, which is in state/placement ?s, to the
;                                 AKR at grasp ?g (the virtual attachment joint)
;   place-akr ?r ?o ?s            drive the attached object to goal state/placement ?s
;                                 (a door to opened, a cup onto a table), then detach it
;
; There is no base pose and no base-move action: the motion planner moves base, arm and
; object together in the A-space, so reaching an object is part of pick-akr / place-akr.
;
; Objects: articulated (doors, drawers, fridges: they stay in the scene and take states
; such as opened/closed), rigid (carried between placements such as on-table) and tools
; (rigid objects that, once held, extend the AKR so that other rigid objects become
; reachable with the tool's tip, e.g. a broom pushing trash from under a bed).
; States and placements are both of type state; a placement additionally holds at most one
; object (declare it with (placement ?s)). An object held by a tool's tip goes only where the
; tip reaches (a broom pushes trash along the floor; it does not lift it into a bin). Two
; articulated objects can be in each other's way: (in-the-way ?c ?t ?o) says ?o cannot be
; opened while ?c is in state ?t (a fridge door and a room door whose swings overlap).
(define (domain akr)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :conditional-effects :universal-preconditions)
  (:types
    akr item grasp config - object
    pose state - config                     ; where the AKR can rest: a named pose, or at a state
    articulated rigid - item
    tool - rigid)

  (:predicates
    (akr-at ?r - akr ?q - config)           ; where the AKR rests
    (hand-empty ?r - akr)                   ; nothing is attached to the gripper
    (tool-ready ?r - akr)                   ; a tool is held and its tip is free
    (holding ?r - akr ?o - item)            ; ?o is part of the AKR
    (held-by-tip ?o - item)                 ; ?o is attached to the tool's tip, not the gripper
    (held-tool ?o - item)                   ; ?o is the tool in the gripper
    (grasp-of ?g - grasp ?o - item)         ; ?g is a grasp (attachment) defined on ?o
    (tip-grasp ?g - grasp)                  ; ?g is made with a held tool's tip
    (tool-handle ?g - grasp)                ; grasping ?g makes the object a usable tool
    (in-state ?o - item ?s - state)         ; ?o is in state or placement ?s
    (allowed ?o - item ?s - state)          ; ?s is a state or placement ?o may be put in
    (placement ?s - state)                  ; ?s holds at most one object
    (occupied ?s - state)
    (reachable ?s - state)                  ; the gripper can reach ?s
    (tip-reachable ?s - state)              ; only a held tool's tip reaches ?s
    (inside ?s - state ?c - item)           ; ?s is inside (or behind) ?c: a drawer's inside,
                                            ; a drawer inside a closet, a door behind a chair ...
    (opening ?s - state)                    ; ... and becomes reachable when ?c is put in ?s,
                                            ; unreachable when ?c is put in any other state
    (in-the-way ?c - item ?t - state ?o - item))  ; while ?c is in ?t, ?o cannot be put in an
                                            ; opening state (two doors whose swings overlap)

  (:action goto-akr
    :parameters (?r - akr ?from ?to - config)
    :precondition (and (akr-at ?r ?from) (hand-empty ?r))
    :effect (and (akr-at ?r ?to) (not (akr-at ?r ?from))))

  (:action pick-akr
    :parameters (?r - akr ?o - item ?g - grasp ?s - state)
    :precondition (and
      (grasp-of ?g ?o)
      (in-state ?o ?s)
      (or (and (not (tip-grasp ?g)) (hand-empty ?r) (reachable ?s))
          (and (tip-grasp ?g) (tool-ready ?r) (tip-reachable ?s))))
    :effect (and
      (holding ?r ?o)
      (not (in-state ?o ?s))
      (forall (?q - config) (when (akr-at ?r ?q) (not (akr-at ?r ?q))))
      (akr-at ?r ?s)
      (when (placement ?s) (not (occupied ?s)))
      (when (tip-grasp ?g) (and (held-by-tip ?o) (not (tool-ready ?r))))
      (when (not (tip-grasp ?g)) (not (hand-empty ?r)))
      (when (tool-handle ?g) (and (held-tool ?o) (tool-ready ?r)))))

  (:action place-akr
    :parameters (?r - akr ?o - item ?s - state)
    :precondition (and
      (holding ?r ?o)
      (allowed ?o ?s)
      (not (occupied ?s))
      (or (and (not (held-by-tip ?o)) (reachable ?s))  ; the tip puts down only where it reaches
          (and (held-by-tip ?o) (tip-reachable ?s)))
      (or (not (held-tool ?o)) (tool-ready ?r))       ; put a tool down only with a free tip
      (forall (?c - item ?t - state)
        (or (not (opening ?s)) (not (in-state ?c ?t)) (not (in-the-way ?c ?t ?o)))))
    :effect (and
      (in-state ?o ?s)
      (not (holding ?r ?o))
      (forall (?q - config) (when (akr-at ?r ?q) (not (akr-at ?r ?q))))
      (akr-at ?r ?s)
      (when (placement ?s) (occupied ?s))
      (when (held-by-tip ?o) (and (not (held-by-tip ?o)) (tool-ready ?r)))
      (when (not (held-by-tip ?o)) (hand-empty ?r))
      (when (held-tool ?o) (and (not (held-tool ?o)) (not (tool-ready ?r))))
      (forall (?space - state)
        (and (when (and (inside ?space ?o) (opening ?s)) (reachable ?space))
             (when (and (inside ?space ?o) (not (opening ?s))) (not (reachable ?space))))))))
