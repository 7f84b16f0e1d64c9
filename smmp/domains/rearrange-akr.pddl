; Rearrangement in the AKR domain (smmp).
;
; m objects stand on m+1 tables, at most one object per table. The robot base, arm and
; the held object form one augmented kinematic representation (AKR), so moving the base
; is part of pick-akr / place-akr: there is no base pose, no base-move action and no
; reachability fact. Same action names as domains/akr.pddl; the second argument is the
; object, the third its placement (the table it is taken from or put on).
(define (domain rearrange-akr)
  (:requirements :strips :typing)
  (:types akr block table - object)
  (:predicates
    (on ?o - block ?t - table)       ; block ?o stands on table ?t
    (clear ?t - table)               ; table ?t holds no block
    (hand-empty ?r - akr)            ; nothing is attached to the AKR's gripper
    (holding ?r - akr ?o - block))   ; ?o is attached to the AKR

  (:action pick-akr
    :parameters (?r - akr ?o - block ?t - table)
    :precondition (and (hand-empty ?r) (on ?o ?t))
    :effect (and (holding ?r ?o) (clear ?t)
                 (not (hand-empty ?r)) (not (on ?o ?t))))

  (:action place-akr
    :parameters (?r - akr ?o - block ?t - table)
    :precondition (and (holding ?r ?o) (clear ?t))
    :effect (and (on ?o ?t) (hand-empty ?r)
                 (not (holding ?r ?o)) (not (clear ?t)))))
