"""The validator judges hand-made trajectories: it catches collisions, broken chains,
limit violations and missed goals, and accepts a clean one."""

import numpy as np
import pytest

from smmp import Failure, Planner
from smmp.ik import base_seeder, sample_goal_configurations
from smmp.motion import Trajectory
from smmp.validate import validate


@pytest.fixture(scope="module")
def door():
    planner = Planner("door_corridor")
    world = planner.initial_world((3.2, -0.2, 0.0))
    pick = planner.action_problem(0, world)
    mp = pick.problem
    seeder = base_seeder(mp.akr, mp.q_start, pick.target_xy, (0.3, 1.0), pick.fixed,
                         free_pose=lambda xy, yaw: mp.scene.grid.is_free(xy))
    goals, _ = sample_goal_configurations(mp.akr, mp.goal, seeder, np.random.default_rng(3),
                                          max_solutions=1, max_tries=300, collision_margin=0.02)
    assert goals, "fixture needs a grasp configuration"
    q_grasp = goals[0]
    place = planner.action_problem(1, planner.world_after(pick, world, q_grasp))
    return planner.problem, pick, q_grasp, place


def traj(mp, waypoints):
    return Trajectory(list(mp.akr.compiled.joint_names), np.asarray(waypoints, dtype=float))


def test_a_stationary_pick_misses_the_goal(door):
    _, pick, _, _ = door
    mp = pick.problem
    res = validate(mp, traj(mp, [mp.q_start] * 5))
    assert not res.success and res.failure is Failure.GOAL and res.reason.startswith("goal:")


def test_a_straight_line_through_the_wall_is_a_collision(door):
    _, pick, _, _ = door
    mp = pick.problem
    q_end = mp.q_start.copy()
    q_end[mp.akr.base_dofs[0]] = 6.0  # drive through the end wall
    res = validate(mp, traj(mp, np.linspace(mp.q_start, q_end, 10)))
    assert not res.success and res.failure is Failure.COLLISION and res.reason.startswith("collision:")


def test_dense_checking_finds_a_collision_between_collision_free_waypoints(door):
    _, pick, _, _ = door
    mp = pick.problem
    a = mp.q_start.copy()
    b = a.copy()
    b[mp.akr.base_dofs[0]] = 6.5  # both ends free (corridor / behind the wall), the segment crosses it
    b[mp.akr.base_dofs[1]] = 1.8
    assert not mp.akr.compiled.in_collision(a) and not mp.akr.compiled.in_collision(b)
    res = validate(mp, traj(mp, [a, b]))
    assert not res.success and res.failure is Failure.COLLISION and res.reason.startswith("collision:")


def test_moving_the_base_away_while_holding_the_handle_breaks_the_chain(door):
    _, _, _, place = door
    mp = place.problem
    q_end = mp.q_start.copy()
    q_end[mp.akr.base_dofs[0]] -= 0.3  # the gripper leaves the handle; the door does not follow
    res = validate(mp, traj(mp, np.linspace(mp.q_start, q_end, 10)))
    assert not res.success and res.failure is Failure.CHAIN and res.reason.startswith("chain constraint:")


def test_joint_limits_are_checked(door):
    _, pick, _, _ = door
    mp = pick.problem
    q = mp.q_start.copy()
    q[mp.akr.arm_dofs[0]] = 3.5  # beyond pi
    res = validate(mp, traj(mp, [mp.q_start, q]))
    assert not res.success and res.failure is Failure.LIMITS and res.reason.startswith("joint limit: shoulder_pan_joint")


def test_a_trajectory_must_start_at_the_start(door):
    _, pick, q_grasp, _ = door
    mp = pick.problem
    res = validate(mp, traj(mp, [q_grasp, q_grasp]))
    assert not res.success and res.failure is Failure.START and "start" in res.reason


def test_holding_still_at_the_grasp_is_valid_and_reaches_the_grasp_goal(door):
    _, pick, q_grasp, place = door
    mp = pick.problem
    mp_at_grasp = type(mp)(**{**mp.__dict__, "q_start": q_grasp})
    res = validate(mp_at_grasp, traj(mp, [q_grasp, q_grasp]))
    assert res.success, res.reason
    # and in the place AKR, holding still keeps the chain but misses the opened goal
    pp = place.problem
    res2 = validate(pp, traj(pp, [pp.q_start, pp.q_start]))
    assert not res2.success and res2.failure is Failure.GOAL and res2.reason.startswith("goal:")
    assert res2.checks["chain_error"] < 1e-3


def test_wrong_joint_names_are_rejected(door):
    _, pick, _, _ = door
    mp = pick.problem
    bad = Trajectory(["a"] * len(mp.q_start), np.array([mp.q_start]))
    assert validate(mp, bad).reason == "trajectory joints do not match the AKR"


def test_a_trajectory_asked_about_twice_is_judged_once(door, monkeypatch):
    """A backend's own check and the orchestrator's ask about the same trajectory: the
    second answer is the first verdict, without a second dense check; another trajectory
    (here one waypoint moved a little) or another problem is judged afresh."""
    import smmp.validate as v

    _, pick, _, place = door
    mp = pick.problem
    q_end = mp.q_start.copy()
    q_end[mp.akr.base_dofs[0]] = 6.25  # a trajectory no other test asks about
    through_wall = traj(mp, np.linspace(mp.q_start, q_end, 10))
    judged = []
    real = v._judge
    monkeypatch.setattr(v, "_judge", lambda problem, t: judged.append(problem) or real(problem, t))
    first = validate(mp, through_wall)
    second = validate(mp, traj(mp, np.linspace(mp.q_start, q_end, 10)))
    assert len(judged) == 1 and second == first and second.checks is not first.checks
    nudged = np.linspace(mp.q_start, q_end, 10)
    nudged[5, mp.akr.base_dofs[1]] += 1e-9
    validate(mp, traj(mp, nudged))
    pp = place.problem
    validate(pp, traj(pp, [pp.q_start] * 3))
    assert len(judged) == 3
