"""household_serve_clean (the paper's 18-action serve-and-clean task): its geometry says
what its README says, and it plans end to end from its PDDL.

The end-to-end plan takes about 30 s here (18 actions): it is marked ``slow``
(``-m "not slow"`` leaves it out, docs/contributing.md).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from smmp import find_problem
from smmp.actions import PlanningSettings, build_action_problem
from smmp.binding import Action
from smmp.ik import base_seeder, sample_goal_configurations
from smmp.kinematics.collision import pair_distances
from smmp.kinematics.compile import compile_tree
from smmp.problem import load_problem
from smmp.world import initial_world, static_geometry

NAME = "household_serve_clean"


@pytest.fixture(scope="module")
def problem():
    return load_problem(find_problem(NAME))


def _swing_clearance(problem, door: str, other: str, other_value: float) -> np.ndarray:
    """Smallest distance of ``door`` to everything else (``other`` door at ``other_value``)
    along its swing from closed to its goal ``opened``, one value per 0.05 rad."""
    world = initial_world(problem, (1.5, 0.0, 0.0))
    (joint_other,) = problem.object(other).joints
    world.object_joints[other][joint_other] = other_value
    obj = problem.object(door)
    c = compile_tree(obj.tree, world.object_poses[door], static=static_geometry(problem, world, exclude=(door,)),
                     self_collision=False)
    (opened,) = obj.goals["opened"].joints.values()
    return np.array([pair_distances(c, np.array([v])).distance.min() for v in np.arange(0.0, opened + 1e-9, 0.05)])


def test_the_fridge_and_the_bedroom_door_are_in_each_others_way(problem):
    # what (in-the-way ...) in problem.pddl says: each opens freely while the other is
    # closed, and neither reaches its opened goal while the other stands open
    fridge_open = problem.object("fridge").goals["opened"].joints["fridge_hinge"]
    door_open = problem.object("bedroom_door").goals["opened"].joints["door_hinge"]
    assert _swing_clearance(problem, "bedroom_door", "fridge", 0.0).min() > 0.0
    assert _swing_clearance(problem, "fridge", "bedroom_door", 0.0).min() > 0.0
    assert _swing_clearance(problem, "bedroom_door", "fridge", fridge_open).min() < 0.0
    assert _swing_clearance(problem, "fridge", "bedroom_door", door_open).min() < 0.0


def test_the_trash_lies_where_the_base_does_not_fit_and_the_gripper_does_not_reach(problem):
    robot = problem.robot
    sofa, table = problem.scene.obstacles["sofa_seat"], problem.scene.obstacles["coffee_table"]
    gap = (table.pose[1, 3] - table.shape.size[1] / 2) - (sofa.pose[1, 3] + sofa.shape.size[1] / 2)
    assert gap < 2 * min(robot.footprint)  # the base cannot enter the gap
    # the gripper's own grasp of the ball where it lies: no collision-free IK solution from
    # 600 seeds, the base seeded all round it up to 1.3 m away (the arm's whole reach)
    world = initial_world(problem, (1.5, 0.0, 0.0))
    ap = build_action_problem(problem, world, Action("pick-akr", "trash", "top"), PlanningSettings())
    mp = ap.problem
    seeder = base_seeder(mp.akr, mp.q_start, ap.target_xy, (0.3, 1.3), free_pose=mp.scene.footprint.free_poses)
    found, report = sample_goal_configurations(mp.akr, mp.goal, seeder, np.random.default_rng(0),
                                               max_solutions=1, max_tries=600, collision_margin=0.0)
    assert found == [], report.describe()


def test_the_broom_head_fits_the_gap_and_the_stick_clears_the_ball(problem):
    broom, trash = problem.object("broom"), problem.object("trash")
    sweep = trash.grasps["sweep"]
    assert sweep.tool == "broom" and sweep.root == "planar" and trash.root == "floating"
    head = broom.tree.links["head"].geometries[0].shape.size
    sofa, table = problem.scene.obstacles["sofa_seat"], problem.scene.obstacles["coffee_table"]
    gap = (table.pose[1, 3] - table.shape.size[1] / 2) - (sofa.pose[1, 3] + sofa.shape.size[1] / 2)
    assert head[1] + 2 * 0.03 < gap  # the head's width plus the safety distance each side


def test_the_task_planner_puts_the_drink_down_because_the_doors_are_in_each_others_way(problem, tmp_path):
    # with the (in-the-way ...) facts: the paper's 18 actions, the drink waiting on the
    # kitchen table; without them the planner opens the bedroom door first and carries the
    # drink straight to the desk (16 actions)
    from smmp.taskplan import SOLVED, create_task_planner, domain_path

    fd = create_task_planner("fast-downward")
    res = fd.solve(domain_path("akr"), problem.pddl)
    assert res.status == SOLVED and res.valid and res.plan_length == 18
    assert ("place-akr", ("robot", "drink", "on_kitchen_table")) in res.actions
    loose = tmp_path / "no-conflict.pddl"
    loose.write_text("".join(line for line in problem.pddl.read_text().splitlines(keepends=True)
                             if "(in-the-way " not in line))
    res = fd.solve(domain_path("akr"), loose)
    assert res.status == SOLVED and res.valid and res.plan_length == 16
    assert ("place-akr", ("robot", "drink", "on_kitchen_table")) not in res.actions


@pytest.mark.slow
def test_household_serve_clean_plans_the_papers_18_actions_from_its_pddl(planned):
    result = json.loads(planned(NAME).read_text())
    assert result["success"], result["failure_reason"]
    assert result["task_plan"]["source"] == "task_planner"
    assert result["actions"] == [
        "pick-akr(fridge, fridge_handle)", "place-akr(fridge, opened)",
        "pick-akr(drink, side)", "place-akr(drink, on_kitchen_table)",
        "pick-akr(fridge, fridge_handle)", "place-akr(fridge, closed)",
        "pick-akr(bedroom_door, door_handle)", "place-akr(bedroom_door, opened)",
        "pick-akr(drink, side)", "place-akr(drink, on_desk)",
        "pick-akr(bedroom_door, door_handle)", "place-akr(bedroom_door, closed)",
        "pick-akr(broom, broom_handle)", "pick-akr(trash, sweep)", "place-akr(trash, swept)",
        "place-akr(broom, on_bench)", "pick-akr(trash, top)", "place-akr(trash, in_trash_can)"]
    assert all(step["success"] for step in result["steps"]) and len(result["steps"]) == 18
    # the replay moves the broom with the hand while its head drags the trash (step 15)
    from smmp.show import frames

    problem = load_problem(find_problem(NAME))
    drawn = [f for f in frames(problem, result) if f.action == "place-akr(trash, swept)"]
    counts = [sum(len(link.geometries) for link in o.tree.links.values()) for o in problem.scene.objects.values()]
    k = list(problem.scene.objects).index("broom")
    broom = slice(sum(counts[:k]), sum(counts[:k + 1]))
    assert not all(np.allclose(a, b) for a, b in zip(drawn[0].objects[broom], drawn[-1].objects[broom]))


def test_the_broom_drags_the_trash_on_the_floor_and_the_gripper_lifts_it(problem):
    # the root constraint follows the grasp that holds the trash: planar under the broom's
    # head (z, roll and pitch kept: the chain constraint of that AKR), floating in the hand
    from smmp.world import Held

    world = initial_world(problem, (2.6, -1.6, np.pi))
    world.held = Held("broom", "broom_handle", "grip", np.eye(4))
    world.held_by_tip = Held("trash", "sweep", "paper", np.eye(4))
    swept = build_action_problem(problem, world, Action("place-akr", "trash", "swept"), PlanningSettings())
    assert swept.problem.akr.constraint == "planar" and swept.problem.akr.chain_dim == 3
    world.held, world.held_by_tip = Held("trash", "top", "paper", np.eye(4)), None
    binned = build_action_problem(problem, world, Action("place-akr", "trash", "in_trash_can"), PlanningSettings())
    assert binned.problem.akr.constraint == "floating" and binned.problem.akr.chain_dim == 0
