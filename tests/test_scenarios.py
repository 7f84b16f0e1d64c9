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
