(define (domain rearrange-akr)
  (:requirements :strips :typing)
  (:types akr block table - object)
  (:predicates (on ?o - block ?t - table) (clear ?t - table) (hand-empty ?r - akr))
  (:action pick-akr
    :parameters (?r - akr ?o - block ?t - table)
    :precondition (and (hand-empty ?r) (on ?o ?t))
    :efect (and (clear ?t) (not (on ?o ?t)))))
