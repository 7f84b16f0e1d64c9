"""The long-horizon scenarios of issue "Long-horizon SMMP": their geometry says what their
README says, and each plans end to end from its PDDL through `smmp plan` (one seed).

Each folder's README.md gives every number and its reason.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from smmp import Planner, find_problem
from smmp.problem import load_problem
from tests.collision_util import object_clearance, tcp_height_bound


def load(name):
    return load_problem(find_problem(name))


def planned_ok(planned, name: str) -> dict:
    """The result of `smmp plan NAME --seed 0`, which must have succeeded from its PDDL."""
    result = json.loads(planned(name).read_text())
    assert result["success"], result["failure_reason"]
    assert result["task_plan"]["source"] == "task_planner"
    return result


# -- stick_closet ---------------------------------------------------------------------------

def test_stick_closet_door_is_beyond_the_gripper_but_not_beyond_the_pole():
    p = load("stick_closet")
    door, pole = p.object("upper_door"), p.object("pole")
    panel = door.tree.links["panel"].geometries[0]
    lowest = (door.link_poses()["panel"] @ panel.origin)[2, 3] - panel.shape.size[2] / 2
    fingertips = 0.015  # past the tcp (docs/problem-format.md: tips 0.165 m, tcp 0.15 m from the flange)
    assert lowest > tcp_height_bound(p.robot) + fingertips + 0.05
    assert not any(g.tool is None for g in door.grasps.values())  # only the pole's tip touches the door
    tip = pole.link_poses()
    length = np.linalg.norm(tip[pole.tip][:3, 3] - tip["grip"][:3, 3])
    assert length == pytest.approx(1.10)


def test_stick_closet_door_swings_shut_without_touching_the_cabinet():
    p = load("stick_closet")
    start = p.object("upper_door").joints["door_hinge"]
    for a in np.linspace(start, 0.0, 30):
        d, other = object_clearance(p, "upper_door", {"door_hinge": float(a)})
        assert d > 0.003, f"hinge {a:.3f}: {other} at {d:.4f} m"
    d, _ = object_clearance(p, "upper_door", {"door_hinge": 0.0})
    assert d < 0.01  # shut: the panel 5 mm in front of the cabinet's edges


def test_stick_closet_pole_lies_on_the_side_table_with_its_grip_overhanging():
    p = load("stick_closet")
    d, other = object_clearance(p, "pole")
    assert other == "side_table" and 0.0 < d <= 0.003
    table = p.scene.obstacles["side_table"]
    grip = p.object("pole").link_poses()["grip"][:3, 3]
    edge = table.pose[0, 3] - table.shape.size[0] / 2
    assert edge - grip[0] >= 0.3  # the fingers close on the pole 0.3 m or more from the table


def test_stick_closet_plans_from_its_pddl(planned):
    result = planned_ok(planned, "stick_closet")
    assert result["actions"] == ["pick-akr(pole, handle)", "pick-akr(upper_door, push)",
                                 "place-akr(upper_door, closed)", "place-akr(pole, on_table)"]


# -- aerial_drawer --------------------------------------------------------------------------

def test_aerial_drawer_flight_envelope_is_the_floating_base_height_limit():
    p = load("aerial_drawer")
    robot = p.robot
    assert robot.base == "floating"
    lo, hi = robot.base_limits["base_z"]
    assert (robot.base_height + lo, robot.base_height + hi) == pytest.approx((0.6, 2.0))
    ceiling = p.scene.obstacles["ceiling"]
    assert ceiling.pose[2, 3] - ceiling.shape.size[2] / 2 >= robot.base_height + hi + 0.4  # the body stays clear of it
    body = robot.tree.links[robot.base_link].geometries
    bottom = min(g.origin[2, 3] - g.shape.size[2] / 2 for g in body)
    assert robot.base_height + lo + bottom > 0.5  # the body never comes near the floor


def test_aerial_drawer_grid_lets_the_drone_fly_over_furniture_but_not_through_walls():
    from smmp.actions import base_footprint, grid_band
    from smmp.world import initial_world, static_geometry

    p = load("aerial_drawer")
    lowest_top, highest_bottom = grid_band(p.robot)
    assert lowest_top == pytest.approx(2.0 - 0.08) and highest_bottom == pytest.approx(0.6 + 0.03)
    world = initial_world(p, (-1.2, -1.0, 0.0))
    footprint = base_footprint(p, static_geometry(p, world))
    centres = [tuple(np.round(o.center, 3)) for o in footprint.obstacles]
    walls = [tuple(np.round(p.scene.obstacles[n].pose[:2, 3], 3)) for n in p.scene.obstacles if n.startswith("wall")]
    assert sorted(centres) == sorted(walls)  # floor, ceiling, side table, nightstand: flown over


def test_a_floating_base_is_seeded_at_every_height_and_heading_of_its_limits():
    from smmp.actions import PlanningSettings, build_action_problem
    from smmp.ik import base_seeder
    from smmp.world import initial_world

    p = load("aerial_drawer")
    action = Planner(p).task_plan().actions[0]
    ap = build_action_problem(p, initial_world(p, (-1.2, -1.0, 0.0)), action, PlanningSettings())
    akr = ap.problem.akr
    seed = base_seeder(akr, ap.problem.q_start, ap.target_xy, ap.seed_reach)
    Q = np.array([seed(np.random.default_rng(k)) for k in range(200)])
    z, yaw = Q[:, akr.base_dof("base_z")], Q[:, akr.base_dof("base_yaw")]
    lo, hi = akr.compiled.lower[akr.base_dof("base_z")], akr.compiled.upper[akr.base_dof("base_z")]
    assert z.min() >= lo and z.max() <= hi and z.max() - z.min() > 0.8 * (hi - lo)
    assert yaw.max() - yaw.min() > 5.0
    assert np.all(Q[:, akr.base_dof("base_roll")] == 0.0) and np.all(Q[:, akr.base_dof("base_pitch")] == 0.0)


def test_aerial_drawer_plans_from_its_pddl_with_the_floating_base_inside_its_envelope(planned):
    from smmp.motion import Failure, Trajectory
    from smmp.replay import replay
    from smmp.validate import validate

    result = planned_ok(planned, "aerial_drawer")
    assert result["actions"] == ["pick-akr(nightstand, handle)", "place-akr(nightstand, opened)",
                                 "pick-akr(box, top)", "place-akr(box, in_drawer)"]
    p = load("aerial_drawer")
    steps = replay(p, result)
    for step in steps:
        akr = step.problem.akr
        assert akr.base_type == "floating" and len(akr.base_dofs) == 6
        z = step.trajectory.waypoints[:, akr.base_dof("base_z")] + p.robot.base_height
        assert z.min() >= 0.6 - 1e-6 and z.max() <= 2.0 + 1e-6
        assert any("floor" in pair for pair in akr.compiled.pair_names)  # the hanging arm is checked against it
    # the gripper leaves the handle it has just let go of: the pair is exempt in the next
    # action only (the drawer's other parts are not)
    pick_box = steps[2].problem.akr.compiled.pair_names
    assert ("gripper_link", "nightstand/handle/0") not in pick_box
    assert ("gripper_link", "nightstand/drawer/0") in pick_box
    assert ("gripper_link", "nightstand/handle/0") in steps[3].problem.akr.compiled.pair_names  # and no longer
    # the box rests on the drawer's floor only: its walls and front keep the safety distance
    place_box = steps[3].problem
    resting = {place_box.akr.compiled.pair_names[k][1] for k in place_box.resting_pairs}
    assert resting == {"nightstand/drawer/1"}  # the floor (URDF order: front, floor, walls, posts)
    # leaving the envelope is a limit violation
    step = steps[2]
    W = step.trajectory.waypoints.copy()
    W[len(W) // 2, step.problem.akr.base_dof("base_z")] = 2.05 - p.robot.base_height
    check = validate(step.problem, Trajectory(step.trajectory.joint_names, W))
    assert check.failure is Failure.LIMITS and "base_z" in check.reason


# -- bedroom_chair_door ---------------------------------------------------------------------

def _hallway_reachable(p, chair_xy) -> bool:
    """With the door open and the chair at ``chair_xy``, can the base drive from the
    bedroom's start region to the dresser's front?"""
    from smmp.actions import base_footprint, base_grid
    from smmp.world import initial_world, static_geometry

    world = initial_world(p, p.start.center)
    world.object_joints["bedroom_door"]["hinge"] = p.object("bedroom_door").goals["opened"].joints["hinge"]
    world.object_poses["chair"] = world.object_poses["chair"].copy()
    world.object_poses["chair"][:2, 3] = chair_xy
    grid = base_grid(p, base_footprint(p, static_geometry(p, world)))
    return grid.reachable(np.asarray(p.start.center[:2]), np.array([2.0, 0.8]))


def test_bedroom_chair_blocks_the_doorway_until_it_is_back_at_the_desk():
    p = load("bedroom_chair_door")
    chair = p.object("chair")
    assert (chair.kind, chair.root) == ("rigid", "planar")
    assert not _hallway_reachable(p, chair.pose[:2, 3])
    assert _hallway_reachable(p, chair.goals["at_desk"].pose[:2, 3])


@pytest.mark.parametrize("name, joint, goal", [("bedroom_door", "hinge", "opened"), ("dresser", "slide", "pulled_out")])
def test_bedroom_door_and_drawer_move_without_touching_the_walls(name, joint, goal):
    p = load("bedroom_chair_door")
    obj = p.object(name)
    for v in np.linspace(obj.joints[joint], obj.goals[goal].joints[joint], 20):
        d, other = object_clearance(p, name, {joint: float(v)})
        assert d > 0.003, f"{name} at {v:.3f}: {other} at {d:.4f} m"


def test_bedroom_chair_stands_clear_of_everything_and_its_goal_too():
    from smmp.kinematics.compile import shape_distance

    p = load("bedroom_chair_door")
    chair = p.object("chair")
    d, other = object_clearance(p, "chair")
    assert d >= 0.05, other
    goal = chair.goals["at_desk"]
    poses = chair.link_poses()
    moved = {n: T.copy() for n, T in poses.items()}
    for T in moved.values():
        T[:2, 3] += goal.pose[:2, 3] - chair.pose[:2, 3]
    gaps = [shape_distance(g.shape, moved[n] @ g.origin, ob.shape, ob.pose)
            for n, link in chair.tree.links.items() for g in link.geometries for ob in p.scene.obstacles.values()]
    assert min(gaps) >= 0.1  # at the desk with room to spare (castors 13 cm from its front)


def test_bedroom_chair_door_plans_from_its_pddl(planned):
    from smmp.replay import replay
    from smmp.world import static_geometry

    result = planned_ok(planned, "bedroom_chair_door")
    assert result["actions"] == ["pick-akr(chair, backrest)", "place-akr(chair, at_desk)",
                                 "pick-akr(bedroom_door, door_handle)", "place-akr(bedroom_door, opened)",
                                 "pick-akr(dresser, drawer_handle)", "place-akr(dresser, pulled_out)"]
    p = load("bedroom_chair_door")
    steps = replay(p, result)
    placed = steps[2].world.object_poses["chair"]  # where the chair was left, before the door
    start = p.object("chair").pose
    assert placed[2, 3] == pytest.approx(start[2, 3], abs=5e-3)  # rolled: height, roll and pitch kept
    assert placed[:3, 2] == pytest.approx(start[:3, 2], abs=5e-3)
    assert np.linalg.norm(placed[:2, 3] - p.object("chair").goals["at_desk"].pose[:2, 3]) <= 0.05
    for step in steps[2:]:  # an obstacle where it was left, for every later action
        statics = {n: T for n, _, T in static_geometry(p, step.world)}
        seat = p.object("chair").tree.links["base"].geometries[2]
        assert statics["chair/base/2"] == pytest.approx(placed @ seat.origin)
        assert "chair/base/2" in step.compiled.static_names


# -- tissue_box -----------------------------------------------------------------------------

def test_tissue_box_task_plan_has_14_actions_in_the_right_order():
    """The task planner, not the scene, orders it: the empty box leaves the tea table before
    the new one arrives, the lid opens before the empty box goes in, the wardrobe opens
    before its drawer and closes after it, and the hand is free for every door and drawer."""
    actions = [str(a) for a in Planner("tissue_box").task_plan().actions]
    assert len(actions) == 14
    pos = {a: i for i, a in enumerate(actions)}
    opened, shut = pos["place-akr(closet_door, closet_open)"], pos["place-akr(closet_door, closet_shut)"]
    pulled, pushed = pos["place-akr(closet_drawer, drawer_out)"], pos["place-akr(closet_drawer, drawer_in)"]
    assert opened < pulled < pos["pick-akr(new_box, top)"] < pushed < shut
    assert pos["pick-akr(old_box, top)"] < pos["place-akr(new_box, on_tea_table)"]
    assert pos["place-akr(trash_can, lid_up)"] < pos["place-akr(old_box, in_bin)"]
    for i, a in enumerate(actions):  # every pick is followed by the place of the same object
        if a.startswith("pick-akr"):
            assert actions[i + 1].startswith("place-akr") and actions[i + 1].split("(")[1].split(",")[0] == \
                a.split("(")[1].split(",")[0]


def test_tissue_box_wardrobe_door_drawer_and_lid_move_without_touching_anything():
    p = load("tissue_box")
    for name, joint, goal in (("closet_door", "door_hinge", "closet_open"), ("closet_drawer", "drawer_slide", "drawer_out"),
                              ("trash_can", "lid_hinge", "lid_up")):
        obj = p.object(name)
        for v in np.linspace(obj.joints[joint], obj.goals[goal].joints[joint], 20):
            d, other = object_clearance(p, name, {joint: float(v)})
            assert d > 0.003, f"{name} at {v:.3f}: {other} at {d:.4f} m"


def test_tissue_box_new_box_rides_out_with_the_drawer():
    """The box lies on the drawer's floor: pulling the drawer out takes it along (the world
    update moves free objects resting on a moved part), so the pick finds it outside."""
    from smmp.actions import apply_action, build_action_problem
    from smmp.binding import Action

    p = load("tissue_box")
    planner = Planner(p)
    world = planner.initial_world(start=p.start.center)
    world.object_joints["closet_door"]["door_hinge"] = 1.7  # opened (the state is what matters here)
    pick = build_action_problem(p, world, Action("pick-akr", "closet_drawer", "handle"), planner.settings)
    world = apply_action(p, world, pick, pick.problem.q_start)  # holding the handle (attachment only)
    place = build_action_problem(p, world, Action("place-akr", "closet_drawer", "drawer_out"), planner.settings)
    q = place.problem.q_start.copy()
    q[place.problem.akr.joint_names.index("drawer_slide")] = 0.22
    after = apply_action(p, world, place, q)
    moved = after.object_poses["new_box"][:3, 3] - world.object_poses["new_box"][:3, 3]
    assert moved == pytest.approx([0.0, -0.22, 0.0], abs=1e-6)  # the drawer slides along -y
    assert after.object_poses["old_box"] == pytest.approx(world.object_poses["old_box"])  # not in the drawer


@pytest.mark.slow
def test_tissue_box_plans_from_its_pddl(planned):
    result = planned_ok(planned, "tissue_box")
    assert len(result["actions"]) == 14
