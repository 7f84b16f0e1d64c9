"""The ``rrt-connect`` backend (OMPL RRT-Connect, SMMP+RC) plans real pick and place
problems, keeps constrained trajectories on the chain manifold, fails cleanly on
impossible problems and repeats itself for a seed. Every result is judged by the core
validator, as the orchestrator does."""

import dataclasses

import numpy as np
import pytest

from smmp import Failure, MotionQuery, Planner
from smmp.ik import base_seeder, sample_goal_configurations, solve_ik
from smmp.motion import JointGoal
from smmp.registry import default_registry
from smmp.stack import method_stack
from smmp.validate import CHAIN_TOL, CHAIN_TOL_DENSE, dense_samples, validate
from smmp_ompl.backend import RRTConnectBackend, wrap_towards
from smmp_ompl.manifold import chain_error

BUDGET = 10.0  # s per solve: generous, these problems solve in well under a second


def ik_goal(ap, seed=3):
    mp = ap.problem
    seeder = base_seeder(mp.akr, mp.q_start, ap.target_xy, (0.3, 1.0), ap.fixed,
                         free_pose=lambda xy, yaw: mp.scene.grid.is_free(xy))
    goals, _ = sample_goal_configurations(mp.akr, mp.goal, seeder, np.random.default_rng(seed),
                                          max_solutions=1, max_tries=300, collision_margin=0.02)
    assert goals, "fixture needs an IK goal configuration"
    return goals[0]


def push_along(akr, q, joint, target, step=0.02, clearance=0.03):
    """Continue an IK solution while ``joint`` moves to ``target`` in small steps (on the
    chain manifold, ``clearance`` from everything): a goal a little way along the manifold."""
    j = akr.compiled.joint_names.index(joint)
    q = q.copy()
    for value in np.linspace(q[j], target, int(np.ceil(abs(target - q[j]) / step)) + 1)[1:]:
        q[j] = value
        q, ok = solve_ik(akr, JointGoal((joint,), (float(value),), 1e-3), q, collision_margin=clearance)
        assert ok, f"fixture: no IK continuation at {joint} = {value:.2f}"
    return q


@pytest.fixture(scope="module")
def door():
    planner = Planner("door_corridor")
    world = planner.initial_world((3.2, -0.2, 0.0))
    pick = planner.action_problem(0, world)
    q_grasp = ik_goal(pick)
    place = planner.action_problem(1, planner.world_after(pick, world, q_grasp))
    return MotionQuery(q_grasp, BUDGET, 11), pick, place


@pytest.fixture(scope="module")
def door_ajar(door):
    """The door place with the goal of pushing the door ajar (0.15 rad, base in the corridor:
    the full 1.5 rad push takes RRT-Connect far longer than a unit test may)."""
    _, _, place = door
    mp = place.problem
    q_goal = push_along(mp.akr, mp.q_start, "hinge", 0.15)
    return dataclasses.replace(mp, goal=JointGoal(("hinge",), (0.15,), 0.05)), MotionQuery(q_goal, BUDGET, 12)


@pytest.fixture(scope="module")
def pick_result(door):
    query, pick, _ = door
    return RRTConnectBackend().solve(pick.problem, query, None)


def test_rrtc_is_the_paper_smmp_rc_stack():
    stack = method_stack(default_registry(), "rrtc")
    assert {k: c.name for k, c in stack.choices.items()} == {
        "task_planner": "fast-downward", "refiner": "nearest",
        "initialiser": "interpolated", "motion_backend": "rrt-connect"}


def test_an_unconstrained_pick_solves_and_passes_the_validator(door, pick_result):
    query, pick, _ = door
    mp = pick.problem
    assert pick_result.success, pick_result.reason
    W = pick_result.trajectory.waypoints
    assert len(W) >= 30
    assert np.array_equal(W[0], mp.q_start) and np.allclose(W[-1], query.q_goal)
    assert validate(mp, pick_result.trajectory).success


def test_the_same_seed_gives_the_same_trajectory(door, pick_result):
    query, pick, _ = door
    again = RRTConnectBackend().solve(pick.problem, query, None)
    assert again.success
    assert np.array_equal(again.trajectory.waypoints, pick_result.trajectory.waypoints)


# The projected space solves this too, but in seconds rather than milliseconds and with a
# spread that makes a wall-clock-bounded unit test flaky on a loaded machine; it is measured
# in docs/rrt-connect.md instead.
def test_a_constrained_door_push_stays_on_the_chain_manifold(door_ajar):
    problem, query = door_ajar
    result = RRTConnectBackend(constrained_space="atlas").solve(problem, query, None)
    assert result.success, result.reason
    akr = problem.akr
    W = result.trajectory.waypoints
    assert max(chain_error(akr, q) for q in W) <= CHAIN_TOL
    between = [chain_error(akr, q) for t, q in dense_samples(akr.compiled, W, 0.015) if not float(t).is_integer()]
    assert max(between) <= CHAIN_TOL_DENSE
    assert validate(problem, result.trajectory).success


def test_a_goal_inside_an_obstacle_fails_with_a_reason(door):
    query, pick, _ = door
    mp = pick.problem
    q_goal = query.q_goal.copy()
    q_goal[mp.akr.base_dofs[:2]] = [5.0, 2.0]  # base centre inside the end wall
    result = RRTConnectBackend().solve(mp, dataclasses.replace(query, q_goal=q_goal), None)
    assert not result.success and result.trajectory is None
    assert result.failure is Failure.COLLISION and "collision" in result.reason


def test_a_goal_walled_off_from_the_start_times_out_without_a_path(door):
    """Behind the closed door: collision-free, but no path leads there; RRT-Connect's
    approximate solution is not taken for one."""
    query, pick, _ = door
    mp = pick.problem
    q_goal = mp.q_start.copy()
    q_goal[mp.akr.base_dofs[:2]] = [6.2, 2.0]
    assert not mp.akr.compiled.in_collision(q_goal, 0.05)
    result = RRTConnectBackend().solve(mp, MotionQuery(q_goal, 1.0, 11), None)
    assert not result.success and result.trajectory is None
    assert result.failure in (Failure.NO_PATH, Failure.TIMEOUT) and result.reason.startswith("no solution within")
    assert result.info["attempt1"]["status"] == "Approximate solution"


def test_goal_yaw_is_wrapped_towards_the_start_within_the_limits(door):
    _, _, place = door
    akr = place.problem.akr
    q_start, q_goal = np.zeros(akr.nq), np.zeros(akr.nq)
    yaw = akr.base_dofs[2]
    lo, hi = akr.compiled.lower[yaw], akr.compiled.upper[yaw]  # a full turn (about the start heading)
    assert hi - lo == pytest.approx(2 * np.pi)
    q_start[yaw], q_goal[yaw] = lo + np.pi + 1.7, lo + 0.1
    assert wrap_towards(akr, q_goal, q_start)[yaw] == q_goal[yaw]  # +2 pi would leave the limits
    q_goal[yaw] = lo  # at the lower limit: +2 pi is the upper limit, the same heading
    assert wrap_towards(akr, q_goal, q_start)[yaw] == pytest.approx(hi)
    hinge = akr.compiled.joint_names.index("hinge")
    q_goal[hinge] = 1.5  # a hinge of range [-pi/2, pi/2] has no second value
    assert wrap_towards(akr, q_goal, q_start)[hinge] == 1.5


def test_the_refiners_alternative_goals_are_planned_towards_at_once(door):
    """A first goal walled off behind the closed door and a reachable alternative: the
    planner grows towards both and ends at the alternative, within a budget that the
    walled-off goal alone spends without a path."""
    query, pick, _ = door
    mp = pick.problem
    walled_off = mp.q_start.copy()
    walled_off[mp.akr.base_dofs[:2]] = [6.2, 2.0]
    result = RRTConnectBackend().solve(mp, MotionQuery(walled_off, 2.0, 11, alternatives=(query.q_goal,)), None)
    assert result.success, result.reason
    assert result.info["goals"] == 2 and result.info["attempt1"]["goal_reached"] == 1
    assert np.allclose(result.trajectory.waypoints[-1], query.q_goal)
    assert validate(mp, result.trajectory).success


def test_goals_that_cannot_be_reached_are_dropped_with_their_reasons(door):
    query, pick, _ = door
    mp = pick.problem
    in_wall = query.q_goal.copy()
    in_wall[mp.akr.base_dofs[:2]] = [5.0, 2.0]
    result = RRTConnectBackend(max_goals=2).solve(
        mp, MotionQuery(in_wall, BUDGET, 11, alternatives=(query.q_goal, in_wall)), None)
    assert result.success, result.reason
    assert result.info["goals"] == 1 and result.info["goals_rejected"] == ["goal configuration in collision"]
