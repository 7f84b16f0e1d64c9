; Task layer of tissue_box in the AKR domain (domains/akr.pddl): the new tissue box from the
; drawer inside the wardrobe onto the tea table, the empty one into the trash can, drawer and
; wardrobe shut again. Names match scene.toml; the states a motion plans to are its goals
; (closet_open, closet_shut, drawer_out, drawer_in, on_tea_table, in_bin, lid_up); in_drawer
; and lid_down are initial states only.
;   The drawer is inside the wardrobe (its states reachable only while the door is open),
; the new box inside the drawer, the can's inside under its lid; the tea table holds one box.
(define (problem tissue-box)
  (:domain akr)
  (:objects
    robot - akr
    closet_door closet_drawer trash_can - articulated
    new_box old_box - rigid
    handle lip top - grasp
    closet_shut closet_open drawer_in drawer_out in_drawer on_tea_table in_bin lid_down lid_up - state)
  (:init
    (hand-empty robot)
    (grasp-of handle closet_door)
    (grasp-of handle closet_drawer)
    (grasp-of lip trash_can)
    (grasp-of top new_box)
    (grasp-of top old_box)
    (in-state closet_door closet_shut)
    (allowed closet_door closet_open)
    (allowed closet_door closet_shut)
    (reachable closet_shut)
    (reachable closet_open)
    (opening closet_open)
    (in-state closet_drawer drawer_in)
    (allowed closet_drawer drawer_out)
    (allowed closet_drawer drawer_in)
    (inside drawer_in closet_door)
    (inside drawer_out closet_door)
    (opening drawer_out)
    (in-state new_box in_drawer)
    (placement in_drawer)
    (occupied in_drawer)
    (inside in_drawer closet_drawer)
    (allowed new_box on_tea_table)
    (in-state old_box on_tea_table)
    (placement on_tea_table)
    (occupied on_tea_table)
    (reachable on_tea_table)
    (allowed old_box in_bin)
    (placement in_bin)
    (inside in_bin trash_can)
    (in-state trash_can lid_down)
    (allowed trash_can lid_up)
    (reachable lid_down)
    (reachable lid_up)
    (opening lid_up))
  (:goal (and (in-state new_box on_tea_table) (in-state old_box in_bin)
              (in-state closet_drawer drawer_in) (in-state closet_door closet_shut))))
