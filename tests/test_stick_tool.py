"""The three stick-tool scenes of the initialisation study (paper appendix "Trajectory
Initialization"): pick up a stick, then touch a point in front of a red cube with its tip.

Scene 1 has no obstacles, scene 2 two small ones, scene 3 one large one; numbers and
reasons are in each folder's README.md.
"""

from __future__ import annotations

import numpy as np
import pytest

from smmp import find_problem
from smmp.actions import PlanningSettings, apply_action, build_action_problem
from smmp.ik import base_seeder, sample_goal_configurations
from smmp.kinematics.tree import Box
from smmp.orchestrator import sample_start
from smmp.problem import load_problem
from smmp.validate import colliding_pair
from smmp.world import initial_world
from tests.collision_util import tcp_height_bound

SCENES = ("stick_tool_1", "stick_tool_2", "stick_tool_3")


def load(name):
    return load_problem(find_problem(name))


@pytest.fixture(scope="module", params=SCENES)
def problem(request):
    return load(request.param)


def _ik_goal(problem, world, action, seed):
    """A seeded, collision-free, grid-reachable IK goal of ``action`` (as the orchestrator asks)."""
    ap = build_action_problem(problem, world, action, PlanningSettings())
    mp = ap.problem
    start_xy = mp.q_start[mp.akr.base_dofs[:2]]
    seeder = base_seeder(mp.akr, mp.q_start, ap.target_xy, ap.seed_reach, ap.fixed, free_pose=mp.scene.footprint.free_poses)
    found, _ = sample_goal_configurations(
        mp.akr, mp.goal, seeder, np.random.default_rng(seed), max_solutions=1, max_tries=100,
        collision_margin=0.02, accept=lambda q: "" if mp.scene.grid.reachable(start_xy, q[mp.akr.base_dofs[:2]]) else "base unreachable")
    return ap, (found[0] if found else None)


def test_the_scene_is_a_stick_tool_task(problem):
    assert problem.robot.name == "mobile_ur5e"
    assert [str(a) for a in problem.actions] == ["pick-akr(stick, handle)", "place-akr(stick, at_target)"]
    stick = problem.object("stick")
    assert (stick.kind, stick.root) == ("tool", "floating")
    assert {"handle", "tip"} <= set(stick.tree.links)
    goal = stick.goals["at_target"]
    assert goal.kind == "pose" and goal.link == "tip" and goal.position_only
    poses = stick.link_poses()
    length = np.linalg.norm(poses["tip"][:3, 3] - poses["handle"][:3, 3])
    assert 0.8 <= length + 0.05 <= 1.0  # grip point 5 cm from the back end
    assert 0.5 <= poses["handle"][2, 3] <= 0.8  # lying at a height the gripper reaches


def test_the_stick_rests_just_above_its_stand(problem):
    """A small gap (the planner exempts object links within 5 cm of an obstacle at the start
    of a place from that obstacle), and only the shaft lies over the stand."""
    stick = problem.object("stick")
    stand = problem.scene.obstacles["stick_stand"]
    poses = stick.link_poses()
    top = stand.pose[2, 3] + stand.shape.size[2] / 2
    radius = stick.tree.links["shaft"].geometries[0].shape.radius
    assert 0.0 < poses["shaft"][2, 3] - radius - top <= 0.02
    # the stand's extent along the stick (handle frame x): grip and tip stay 5 cm clear of it
    T = poses["handle"]
    centre = (T[:3, :3].T @ (stand.pose[:3, 3] - T[:3, 3]))[0]
    half = (np.abs(T[:3, :3].T @ stand.pose[:3, :3]) @ (np.asarray(stand.shape.size) / 2))[0]
    tip_x = (T[:3, :3].T @ (poses["tip"][:3, 3] - T[:3, 3]))[0]
    assert 0.20 + 0.05 <= centre - half and centre + half <= tip_x - 0.10 - 0.05


def test_the_tip_goal_lies_just_outside_the_red_cube(problem):
    cube = problem.scene.obstacles["target_cube"]
    goal = problem.object("stick").goals["at_target"]
    local = np.linalg.inv(cube.pose) @ np.append(goal.pose[:3, 3], 1.0)
    outside = np.maximum(np.abs(local[:3]) - np.asarray(cube.shape.size) / 2, 0.0)
    gap = float(np.linalg.norm(outside))
    assert 0.04 <= gap - goal.tolerance and gap <= 0.15  # close, but the tip clears the safety distance


def test_the_arm_alone_cannot_reach_the_tip_goal(problem):
    """Bound on the tcp height for any joint values (``tcp_height_bound``)."""
    bound = tcp_height_bound(problem.robot)
    goal = problem.object("stick").goals["at_target"]
    assert goal.pose[2, 3] - goal.tolerance > bound + 0.05


def test_the_start_region_holds_collision_free_starts(problem):
    rng = np.random.default_rng(0)
    for _ in range(3):
        x, y, yaw = sample_start(problem, rng)
        assert problem.start.contains(x, y, yaw)
    # far from the stick: navigation is part of the task
    grip = problem.object("stick").link_poses()["handle"][:2, 3]
    cx, cy, _ = problem.start.center
    assert np.hypot(grip[0] - cx, grip[1] - cy) > 3.0


@pytest.mark.parametrize("seed", [0, 1])
def test_both_actions_have_ik_goals(problem, seed):
    """Pick, then place with the stick attached (world advanced by a pick ending at its goal)."""
    start = sample_start(problem, np.random.default_rng(seed))
    world = initial_world(problem, start)
    for i, spec in enumerate(problem.actions):
        ap, q_goal = _ik_goal(problem, world, spec, seed * 10 + i)
        assert colliding_pair(ap.problem.akr.compiled, ap.problem.q_start) is None, f"{spec}: start in collision"
        assert q_goal is not None, f"{spec}: no IK goal from start {start}"
        world = apply_action(problem, world, ap, q_goal)
    assert world.held is None  # the place detached the stick again


def _blocked_by(problem, a, b) -> set[str]:
    """Obstacles met by the straight base path a -> b (2-D; the base as a disc of its half
    width), other than one the base stands next to at either end (the stand at the pick)."""
    r = min(problem.robot.footprint)
    hit = set()
    for name, ob in problem.scene.obstacles.items():
        assert isinstance(ob.shape, Box) and np.allclose(ob.pose[:3, :3], np.eye(3))
        half = np.asarray(ob.shape.size[:2]) / 2 + r
        if any(np.all(np.abs(np.asarray(e) - ob.pose[:2, 3]) <= half) for e in (a, b)):
            continue
        for s in np.linspace(0.0, 1.0, 200):
            p = (1 - s) * np.asarray(a) + s * np.asarray(b)
            if np.all(np.abs(p - ob.pose[:2, 3]) <= half):
                hit.add(name)
                break
    return hit


def _straight_legs(problem, seed):
    """Base positions: start, the pick's IK goal, the place's IK goal (the interpolated paths)."""
    start = sample_start(problem, np.random.default_rng(seed))
    world = initial_world(problem, start)
    points = [np.asarray(start[:2])]
    for i, a in enumerate(problem.actions):
        ap, q = _ik_goal(problem, world, a, seed * 10 + i)
        points.append(q[ap.problem.akr.base_dofs[:2]])
        world = apply_action(problem, world, ap, q)
    return points


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_obstacles_stand_between_start_stick_and_target(seed):
    """Scene 1: nothing in the way of the straight paths start -> stick -> target but the
    stick's own stand and the target's post (the base may pass close to it when it picks from the far side);
    scene 2: a small block on each of them; scene 3: the large block across the first one."""
    p1, p2, p3 = (load(name) for name in SCENES)
    s, pick, place = _straight_legs(p1, seed)
    # (the place goal may stand on the far side of the target's own post and cube)
    target = {"stick_stand", "target_post", "target_cube"}
    assert _blocked_by(p1, s, pick) <= {"stick_stand"} and _blocked_by(p1, pick, place) <= target
    s, pick, place = _straight_legs(p2, seed)
    assert "block_a" in _blocked_by(p2, s, pick) and "block_b" in _blocked_by(p2, pick, place)
    s, pick, _ = _straight_legs(p3, seed)
    assert "big_block" in _blocked_by(p3, s, pick)


def test_the_large_block_hides_the_stick_from_the_whole_start_region():
    p3 = load("stick_tool_3")
    big = p3.scene.obstacles["big_block"]
    grip = p3.object("stick").link_poses()["handle"][:2, 3]
    for x in p3.start.x:
        for y in p3.start.y:
            assert "big_block" in _blocked_by(p3, (x, y), grip)
    assert big.shape.size[0] * big.shape.size[1] > 10 * max(  # "much larger" than scene 2's blocks
        o.shape.size[0] * o.shape.size[1] for n, o in load("stick_tool_2").scene.obstacles.items()
        if n.startswith("block"))
