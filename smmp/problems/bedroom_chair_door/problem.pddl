; Task layer of bedroom_chair_door in the AKR domain (domains/akr.pddl): open the dresser's
; drawer in the hallway. Names match scene.toml: objects chair (grasp backrest, goal
; at_desk; by_door is where it stands), bedroom_door (grasp door_handle, goal opened; closed
; at the start) and dresser (grasp drawer_handle, goal pulled_out; shut at the start).
; The door is behind the chair until the chair is put at the desk, and the dresser behind
; the door until it is opened (inside / opening).
(define (problem bedroom-chair-door)
  (:domain akr)
  (:objects
    robot - akr
    chair - rigid
    bedroom_door dresser - articulated
    backrest door_handle drawer_handle - grasp
    by_door at_desk closed opened shut pulled_out - state)
  (:init
    (hand-empty robot)
    (grasp-of backrest chair)
    (in-state chair by_door)
    (allowed chair at_desk)
    (placement by_door)
    (placement at_desk)
    (occupied by_door)
    (reachable by_door)
    (reachable at_desk)
    (opening at_desk)
    (grasp-of door_handle bedroom_door)
    (in-state bedroom_door closed)
    (allowed bedroom_door opened)
    (inside closed chair)
    (reachable opened)
    (opening opened)
    (grasp-of drawer_handle dresser)
    (in-state dresser shut)
    (allowed dresser pulled_out)
    (inside shut bedroom_door)
    (inside pulled_out bedroom_door))
  (:goal (in-state dresser pulled_out)))
