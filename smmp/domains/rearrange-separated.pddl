; Rearrangement in the separated base-arm domain (smmp), for comparison with
; domains/rearrange-akr.pddl.
;
; The mobile base and the arm are planned separately, as in domains that decouple them:
; (i) extra state predicates for the base pose and for which table the arm reaches from
; which base pose, (ii) an extra action, move-base, and (iii) pick and place take the
; base pose as one more parameter.
(define (domain rearrange-separated)
  (:requirements :strips :typing)
  (:types mobile-robot block table base-pose - object)
  (:predicates
    (on ?o - block ?t - table)
    (clear ?t - table)
    (hand-empty ?r - mobile-robot)
    (holding ?r - mobile-robot ?o - block)
    (base-at ?r - mobile-robot ?b - base-pose)        ; the base stands at pose ?b
    (reachable ?t - table ?b - base-pose))     ; the arm reaches table ?t from pose ?b

  (:action move-base
    :parameters (?r - mobile-robot ?from ?to - base-pose)
    :precondition (base-at ?r ?from)
    :effect (and (base-at ?r ?to) (not (base-at ?r ?from))))

  (:action pick
    :parameters (?r - mobile-robot ?o - block ?t - table ?b - base-pose)
    :precondition (and (hand-empty ?r) (on ?o ?t) (base-at ?r ?b) (reachable ?t ?b))
    :effect (and (holding ?r ?o) (clear ?t)
                 (not (hand-empty ?r)) (not (on ?o ?t))))

  (:action place
    :parameters (?r - mobile-robot ?o - block ?t - table ?b - base-pose)
    :precondition (and (holding ?r ?o) (clear ?t) (base-at ?r ?b) (reachable ?t ?b))
    :effect (and (on ?o ?t) (hand-empty ?r)
                 (not (holding ?r ?o)) (not (clear ?t)))))
