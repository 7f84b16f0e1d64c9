"""World state across the actions of a plan (issue "Long-horizon SMMP", deliverable 3).

After each action every object keeps the joint values and pose it was left in; an object
the robot still carries moves with the hand; a placed object is an obstacle of its shape
for every later action; a held tool is part of the robot's collision model. Checked on
the worlds a real plan passes through (stick_closet: pole picked, its tip on the wardrobe
door, the door shut, the pole put back), rebuilt from the plan's trajectories exactly as
the orchestrator advances them.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from smmp import Planner
from smmp.actions import PlanningSettings, apply_action, build_action_problem, tool_link
from smmp.binding import Action
from smmp.kinematics.tree import Box
from smmp.problem import Obstacle
from smmp.motion import Failure
from smmp.validate import colliding_pair, validate
from smmp.world import static_geometry


@pytest.fixture(scope="module")
def closet_plan():
    """(planner, actions, worlds before each action and after the last, action problems,
    the plan's result)."""
    planner = Planner("stick_closet")
    result = planner.plan(seed=0)
    assert result.success, result.failure_reason
    actions = planner.task_plan().actions
    worlds, aps = [planner.initial_world(start=result.start)], []
    for action, step in zip(actions, result.steps):
        ap = build_action_problem(planner.problem, worlds[-1], action, planner.settings)
        aps.append(ap)
        worlds.append(apply_action(planner.problem, worlds[-1], ap, step.trajectory.waypoints[-1]))
    return planner, actions, worlds, aps, result


def test_the_plan_picks_the_pole_uses_its_tip_on_the_door_and_puts_it_back(closet_plan):
    _, actions, worlds, _, _ = closet_plan
    assert [str(a) for a in actions] == ["pick-akr(pole, handle)", "pick-akr(upper_door, push)",
                                         "place-akr(upper_door, closed)", "place-akr(pole, on_table)"]
    assert [w.carried() for w in worlds] == [(), ("pole",), ("pole", "upper_door"), ("pole",), ()]


def test_every_object_keeps_its_state_unless_the_action_moves_it(closet_plan):
    planner, actions, worlds, aps, _ = closet_plan
    problem = planner.problem
    for action, before, after in zip(actions, worlds, worlds[1:]):
        for name in problem.scene.objects:
            if name in after.carried() or (action.verb == "place-akr" and name == action.object):
                continue  # carried along, or just put into its goal state
            assert after.object_joints[name] == before.object_joints[name], f"{action}: {name}"
            assert np.array_equal(after.object_poses[name], before.object_poses[name]), f"{action}: {name}"
    door = problem.object("upper_door")
    assert worlds[0].object_joints["upper_door"]["door_hinge"] == pytest.approx(1.4)
    for w in worlds[3:]:  # shut by action 3 and left shut
        assert abs(w.object_joints["upper_door"]["door_hinge"]) <= door.goals["closed"].tolerance
    # the shut door is what the last action plans around: its panel where the hinge left it
    assert "upper_door/panel/0" in aps[3].problem.akr.compiled.static_names
    statics = {name: pose for name, _, pose in static_geometry(problem, worlds[3], exclude=("pole",))}
    panel = door.tree.links["panel"].geometries[0]
    shut = door.link_poses(worlds[3].object_joints["upper_door"])["panel"] @ panel.origin
    assert statics["upper_door/panel/0"] == pytest.approx(shut)
    assert not np.allclose(shut, door.link_poses()["panel"] @ panel.origin, atol=0.1)  # not where it was


def test_a_carried_object_moves_with_the_hand(closet_plan):
    planner, _, worlds, aps, result = closet_plan
    problem = planner.problem
    for k in (1, 2, 3):  # the pole in the gripper after picking it, through the door's actions
        q = result.steps[k - 1].trajectory.waypoints[-1]
        T_ee = aps[k - 1].problem.akr.compiled.link_pose(q, problem.robot.ee_link)
        assert worlds[k].object_poses["pole"] == pytest.approx(T_ee @ worlds[k].held.attach, abs=1e-9)
    assert not np.allclose(worlds[3].object_poses["pole"], worlds[0].object_poses["pole"], atol=0.1)
    goal = problem.object("pole").goals["on_table"]
    assert np.linalg.norm(worlds[4].object_poses["pole"][:3, 3] - goal.pose[:3, 3]) <= goal.tolerance


def test_a_placed_object_is_an_obstacle_of_its_shape_for_later_actions():
    """rigid_pick_place: the box set down on table_b is where the next action's collision
    model has it (asked here with a second pick of the same box)."""
    planner = Planner("rigid_pick_place")
    result = planner.plan(seed=0)
    assert result.success, result.failure_reason
    problem, world = planner.problem, planner.initial_world(start=result.start)
    for action, step in zip(planner.task_plan().actions, result.steps):
        ap = build_action_problem(problem, world, action, planner.settings)
        world = apply_action(problem, world, ap, step.trajectory.waypoints[-1])
    placed = world.object_poses["box"]
    goal = problem.object("box").goals["on_table_b"]
    assert np.linalg.norm(placed[:3, 3] - goal.pose[:3, 3]) <= goal.tolerance
    later = build_action_problem(problem, world, Action("pick-akr", "box", "top"), PlanningSettings())
    compiled = later.problem.akr.compiled
    statics = {name: (shape, pose) for name, shape, pose in static_geometry(problem, world)}
    shape, pose = statics["box/box/0"]
    box = problem.object("box").tree.links["box"].geometries[0]
    assert shape == box.shape and pose == pytest.approx(placed @ box.origin)
    assert any(b == "box/box/0" for _, b in compiled.pair_names)  # the robot is checked against it


def test_a_held_tool_is_part_of_the_robot_collision_model(closet_plan):
    planner, _, worlds, aps, result = closet_plan
    for ap in aps[1:3]:  # the tip reaching the door, and shutting it
        compiled = ap.problem.akr.compiled
        links = {a for a, _ in compiled.pair_names} | {b for _, b in compiled.pair_names}
        assert {tool_link("pole", n) for n in ("grip", "pole", "cap")} <= links
        assert ("forearm_link", tool_link("pole", "pole")) in compiled.pair_names or \
               (tool_link("pole", "pole"), "forearm_link") in compiled.pair_names  # self collision too
        assert not any(n.startswith("pole/") for n in compiled.static_names)  # not an obstacle now
    # an obstacle where the pole's cap passes half way through the tip's approach to the door
    # stands in the way of the robot holding the pole: the planned trajectory collides with it
    problem = copy.deepcopy(planner.problem)
    world, action, W = worlds[1], planner.task_plan().actions[1], result.steps[1].trajectory.waypoints
    mid = len(W) // 2
    cap = aps[1].problem.akr.compiled.link_pose(W[mid], tool_link("pole", "cap"))
    pose = np.eye(4)
    pose[:3, 3] = cap[:3, 3]
    problem.scene.obstacles["probe"] = Obstacle("probe", Box((0.04, 0.04, 0.04)), pose)
    probed = build_action_problem(problem, world, action, planner.settings).problem
    assert colliding_pair(probed.akr.compiled, probed.q_start) is None
    hit = colliding_pair(probed.akr.compiled, W[mid])
    assert hit is not None and "probe" in hit and "pole." in hit
    check = validate(probed, result.steps[1].trajectory)
    assert check.failure is Failure.COLLISION and "probe" in check.reason
