"""Mechanisms the long-horizon scenarios needed, each on its own: the base's heading limits
follow the start heading, an empty hand's approach is judged from the tucked arm (and the
warm start folds the arm while the base drives), the look-ahead pools every branch, and a
timing that interpolation cannot find is found by collocation."""

from __future__ import annotations

import numpy as np
import pytest

from smmp import Planner
from smmp.actions import apply_action, build_action_problem
from smmp.binding import Action
from smmp.ik import into_limits
from smmp.motion import MotionQuery, Trajectory
from smmp.timing import time_parameterise
from smmp_initialisers.astar import AStarInitialiser


@pytest.fixture(scope="module")
def door():
    return Planner("door_corridor")


def test_heading_limits_are_a_full_turn_around_the_start_heading(door):
    """A base facing west (yaw 3.1) that must face a little further round turns 0.2 rad,
    not a whole turn the other way: the AKR's yaw limits are [yaw0 - pi, yaw0 + pi]."""
    world = door.initial_world(start=(-1.0, 0.0, 3.1))
    ap = build_action_problem(door.problem, world, door.task_plan().actions[0], door.settings)
    akr = ap.problem.akr
    k = akr.base_dof("base_yaw")
    assert (akr.compiled.lower[k], akr.compiled.upper[k]) == pytest.approx((3.1 - np.pi, 3.1 + np.pi))
    q = ap.problem.q_start.copy()
    q[k] = -2.98  # the same heading as 3.30
    assert into_limits(akr, q)[k] == pytest.approx(-2.98 + 2 * np.pi)
    # the world writes the heading in (-pi, pi] again after the action
    end = ap.problem.q_start.copy()
    end[k] = 3.30
    after = apply_action(door.problem, world, ap, end)
    assert after.robot["base_yaw"] == pytest.approx(3.30 - 2 * np.pi)


def test_an_empty_hands_approach_is_judged_from_the_tucked_arm(door):
    """The pick's goals are ranked (and its arm seeds drawn) from the start with the arm
    folded, whatever arm pose the previous action left; places keep the start."""
    world = door.initial_world(start=(-1.0, 0.0, 0.0))
    world.robot.update({"shoulder_pan_joint": 2.0, "elbow_joint": -1.0})  # left by an earlier action
    pick = build_action_problem(door.problem, world, door.task_plan().actions[0], door.settings)
    akr, robot = pick.problem.akr, door.problem.robot
    assert pick.reference is not None
    assert pick.reference[akr.arm_dofs] == pytest.approx([robot.home[n] for n in akr.arm_joint_names])
    assert pick.reference[akr.base_dofs] == pytest.approx(pick.problem.q_start[akr.base_dofs])
    assert pick.problem.q_start[akr.arm_dofs][0] == pytest.approx(2.0)  # the motion still starts there
    held = apply_action(door.problem, world, pick, pick.problem.q_start)
    place = build_action_problem(door.problem, held, door.task_plan().actions[1], door.settings)
    assert place.reference is None


def test_the_warm_start_folds_the_arm_while_the_base_drives(door):
    world = door.initial_world(start=(-2.0, 0.0, 0.0))
    world.robot.update({"shoulder_pan_joint": 2.0, "elbow_joint": -1.0})
    ap = build_action_problem(door.problem, world, door.task_plan().actions[0], door.settings)
    mp, akr = ap.problem, ap.problem.akr
    goal = mp.q_start.copy()
    goal[akr.base_dofs[:2]] = (4.2, -0.3)
    goal[akr.arm_dofs] = 0.5
    W = AStarInitialiser(tuck_distance=1.0).initial_trajectory(mp, MotionQuery(goal), 30).waypoints
    home = np.array(mp.arm_home)
    assert W[0, akr.arm_dofs] == pytest.approx(mp.q_start[akr.arm_dofs])
    assert W[15, akr.arm_dofs] == pytest.approx(home)  # tucked half way
    assert W[-1, akr.arm_dofs] == pytest.approx(goal[akr.arm_dofs])
    flat = AStarInitialiser(tuck_distance=0.0).initial_trajectory(mp, MotionQuery(goal), 30).waypoints
    assert not np.allclose(flat[15, akr.arm_dofs], home)  # without it: straight from start to goal
    short = goal.copy()
    short[akr.base_dofs[:2]] = mp.q_start[akr.base_dofs[:2]] + 0.3  # a short drive keeps the straight arm
    W = AStarInitialiser(tuck_distance=1.0).initial_trajectory(mp, MotionQuery(short), 30).waypoints
    assert not np.allclose(W[15, akr.arm_dofs], home)


def test_look_ahead_samples_the_next_action_in_every_branch():
    """The window refiner asks for the next action's request in the world of each of the
    current action's key configurations, not only the first, in every layer before the
    window's last (the last skips worlds that cannot lead the best chain: test_refine.py)."""
    from smmp.motion import Deadline
    from smmp.orchestrator import action_request
    from smmp_keyconfigs.window import WindowRefiner

    planner = Planner("door_corridor")
    world = planner.initial_world(start=(-1.0, 0.0, 0.0))
    ap, request = action_request(planner.problem, planner.task_plan().actions, 0, world, 0, planner.settings,
                                 Deadline(30.0))
    asked = []
    original = request.next_request

    def spy(q):
        asked.append(np.array(q))
        return original(q)

    from dataclasses import replace

    selection = WindowRefiner(2, 6, 4, 300, 0.02, 0.0).select_goals(replace(request, next_request=spy))
    assert len(selection.goals) > 1 and len(asked) == len(selection.goals)
    assert len({tuple(np.round(q, 6)) for q in asked}) == len(asked)  # one world per key configuration


def test_a_timing_interpolation_cannot_find_is_found_by_collocation():
    """A drawer pulled out at a steady rate while base and arm follow (from a bedroom_chair_door
    plan): TOPP-RA with interpolated constraints calls it not controllable; collocation
    times it within the limits."""
    import smmp.timing as timing
    from smmp.errors import SmmpError
    from tests.data.long_horizon import DRAWER_PULL

    W = np.array(DRAWER_PULL["waypoints"])
    traj = Trajectory(DRAWER_PULL["joint_names"], W)
    vel, acc = np.array(DRAWER_PULL["velocity"]), np.array(DRAWER_PULL["acceleration"])
    interpolated = tuple(a for a in timing.ATTEMPTS if a[0] == "interpolation")
    monkey = pytest.MonkeyPatch()
    monkey.setattr(timing, "ATTEMPTS", interpolated)
    with pytest.raises(SmmpError, match="not controllable"):
        time_parameterise(traj, vel, acc)
    monkey.undo()
    timed = time_parameterise(traj, vel, acc)
    assert np.all(np.abs(timed.velocities) <= vel * 1.001) and np.all(np.abs(timed.accelerations) <= acc * 1.001)
    assert timed.positions[-1] == pytest.approx(W[-1])
