; The separated base-arm domain of smmp, for comparison with domains/akr.pddl.
;
; Here the mobile base and the arm are planned separately, as in task-planning domains that
; decouple them. Compared with the AKR domain it needs
;   (i)   more state predicates: the base pose (base-at) and which states the arm reaches
;         from which base pose (reachable-from);
;   (ii)  an extra action, move-base, that only moves the base;
;   (iii) more action parameters: pick and place also name the base pose they are done from.
; While an articulated object is held, the base may not move (the object is fixed in the
; scene), so opening a door is done from one base pose.
;
;   move-base ?r ?from ?to        ?from ?to - base-pose
;   pick      ?r ?o ?g ?s ?b      grasp ?o at ?g in state/placement ?s from base pose ?b
;   place     ?r ?o ?s ?b         put ?o into state/placement ?s from base pose ?b
(define (domain separated)
  (:requirements :strips :typing :negative-preconditions :conditional-effects)
  (:types
    mobile-robot item grasp state base-pose - object
    articulated rigid - item)

  (:predicates
    (base-at ?r - mobile-robot ?b - base-pose)
    (hand-empty ?r - mobile-robot)
    (holding ?r - mobile-robot ?o - item)
    (base-locked ?r - mobile-robot)            ; an articulated object is held
    (fixed-in-scene ?o - item)                 ; ?o is articulated (a door, a drawer)
    (grasp-of ?g - grasp ?o - item)
    (in-state ?o - item ?s - state)
    (allowed ?o - item ?s - state)
    (placement ?s - state)
    (occupied ?s - state)
    (reachable-from ?s - state ?b - base-pose) ; the arm reaches ?s from base pose ?b
    (enclosed ?s - state)                      ; ?s is inside a closed container
    (inside ?s - state ?c - item)
    (opening ?s - state))

  (:action move-base
    :parameters (?r - mobile-robot ?from ?to - base-pose)
    :precondition (and (base-at ?r ?from) (not (base-locked ?r)))
    :effect (and (base-at ?r ?to) (not (base-at ?r ?from))))

  (:action pick
    :parameters (?r - mobile-robot ?o - item ?g - grasp ?s - state ?b - base-pose)
    :precondition (and (hand-empty ?r) (grasp-of ?g ?o) (in-state ?o ?s)
                       (base-at ?r ?b) (reachable-from ?s ?b) (not (enclosed ?s)))
    :effect (and (holding ?r ?o) (not (hand-empty ?r)) (not (in-state ?o ?s))
                 (when (placement ?s) (not (occupied ?s)))
                 (when (fixed-in-scene ?o) (base-locked ?r))))

  (:action place
    :parameters (?r - mobile-robot ?o - item ?s - state ?b - base-pose)
    :precondition (and (holding ?r ?o) (allowed ?o ?s) (not (occupied ?s))
                       (base-at ?r ?b) (reachable-from ?s ?b) (not (enclosed ?s)))
    :effect (and (in-state ?o ?s) (hand-empty ?r) (not (holding ?r ?o)) (not (base-locked ?r))
                 (when (placement ?s) (occupied ?s))
                 (forall (?space - state)
                   (and (when (and (inside ?space ?o) (opening ?s)) (not (enclosed ?space)))
                        (when (and (inside ?space ?o) (not (opening ?s))) (enclosed ?space)))))))
