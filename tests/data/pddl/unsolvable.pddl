; Two objects cannot share one table: no plan exists (domains/rearrange-akr.pddl).
(define (problem unsolvable)
  (:domain rearrange-akr)
  (:objects robot - akr obj1 obj2 - block table0 table1 table2 - table)
  (:init (hand-empty robot) (on obj1 table1) (on obj2 table2) (clear table0))
  (:goal (and (on obj1 table0) (on obj2 table0))))
