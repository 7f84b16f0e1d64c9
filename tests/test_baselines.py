"""The baselines BL1 and BL2 (paper, "Comparisons with Baselines"): base first, then the arm.

They run through the same orchestrator and strict validator as every method; their
trajectories are in the action's AKR (base, arm and object joints).
"""

import numpy as np
import pytest

from smmp import Action, Failure, Planner, PlanningSettings
from smmp.motion import Deadline
from smmp.refine import GoalRequest
from smmp.registry import default_registry
from smmp.stack import stack_from_dict
from smmp_baselines.region import RegionGoal
from smmp_baselines.steps import fixed_step, nudge_offsets, remaining_step, walk

DOOR_START = (-1.23, -1.38, 0.0)
# small budgets: the tests check behaviour, not success rates
FAST = {"ik_attempts": 20, "smooth_iterations": 20}
FAST_BL2 = {**FAST, "nudges": 6, "nudge_attempts": 3}


@pytest.fixture(scope="module")
def door():
    return Planner("door_corridor").problem


@pytest.fixture(scope="module")
def registry():
    return default_registry()


def plan(problem, registry, method, params, seed=0, start=DOOR_START):
    stack = stack_from_dict({"method": method, "motion_backend": params}, registry, "test")
    settings = PlanningSettings(time_budget=6.0, backtracks=2)  # a failed door ends before its budget
    return Planner(problem, stack=stack, settings=settings, registry=registry).plan(
        seed=seed, start=start)


@pytest.fixture(scope="module")
def door_bl1(door, registry):
    return plan(door, registry, "bl1", FAST)


@pytest.mark.parametrize("method", ["bl1", "bl2"])
def test_baselines_give_the_validator_trajectories_in_the_akr_of_each_action(door, registry, door_bl1, method):
    result = door_bl1 if method == "bl1" else plan(door, registry, "bl2", FAST_BL2)
    assert result.steps, "no step was planned"
    assert result.success or result.failure is not Failure.ERROR, result.failure_reason
    pick = result.steps[0]
    assert pick.action == Action("pick-akr", "door", "handle") and pick.trajectory is not None
    assert pick.trajectory.joint_names[:3] == ("base_x", "base_y", "base_yaw")
    assert "validation" in pick.info
    if len(result.steps) > 1:  # the opening: base, arm and the door's hinge, judged with the chain constraint
        place = result.steps[1]
        assert place.trajectory is not None and place.trajectory.joint_names[-1] == "hinge"
        W = np.asarray(place.trajectory.waypoints)
        assert W.shape[1] == len(place.trajectory.joint_names)
        assert place.success or place.failure_reason


def test_pick_moves_the_base_first_then_only_the_arm(door_bl1):
    W = np.asarray(door_bl1.steps[0].trajectory.waypoints)
    base, arm = W[:, :3], W[:, 3:9]
    moving_base = np.any(np.abs(np.diff(base, axis=0)) > 1e-9, axis=1)
    moving_arm = np.any(np.abs(np.diff(arm, axis=0)) > 1e-9, axis=1)
    assert not np.any(moving_base & moving_arm)  # never both in one segment
    last_base = np.nonzero(moving_base)[0].max()
    assert not np.any(moving_arm[: last_base + 1])


def test_same_seed_same_trajectories(door, registry, door_bl1):
    """bl1 fails this door; its plan ends when its backtracks are spent, before the clock
    would stop it (where the clock stops a plan is not a seeded choice)."""
    again = plan(door, registry, "bl1", FAST)
    assert again.failure_reason == door_bl1.failure_reason
    for a, b in zip(door_bl1.steps, again.steps):
        np.testing.assert_array_equal(a.trajectory.waypoints, b.trajectory.waypoints)


def test_fixed_step_is_constant_and_remaining_step_recovers_from_a_nudge():
    assert fixed_step(np.array([0.0]), np.array([1.5]), 30) == pytest.approx(0.05)
    # after being nudged to 0.5 at step 10 of 30, BL2 spreads what is left over the 20 steps left
    assert remaining_step(np.array([0.5]), np.array([1.5]), 20) == pytest.approx(0.05)
    assert remaining_step(np.array([0.6]), np.array([1.5]), 20) == pytest.approx(0.045)
    values = walk("bl2", [0.0], [1.5], 30, lambda k, v, n: "ok").values
    assert values[-1] == pytest.approx([1.5]) and len(values) == 30
    values = walk("bl1", [0.0], [1.5], 30, lambda k, v, n: "ok").values
    np.testing.assert_allclose(np.diff(np.ravel(values)), 0.05)


def test_nudges_are_tenths_of_the_step_alternating_in_sign():
    offs = np.ravel(nudge_offsets(np.array([0.05]), 4))
    np.testing.assert_allclose(offs, [0.005, -0.005, 0.01, -0.01])
    assert len(nudge_offsets(np.array([0.05]), 100)) == 100


def test_bl2_nudges_the_object_past_a_colliding_value_where_bl1_fails():
    # the arm cannot hold the handle (collision) for object values in (0.49, 0.515)
    def solve(k, value, nudge):
        return None if 0.49 < value[0] < 0.515 else ("arm", float(value[0]))

    bl1 = walk("bl1", [0.0], [1.5], 30, solve)
    assert bl1.failed_at == 10 and bl1.nudges == 0  # 10 * 0.05 = 0.5 collides
    bl2 = walk("bl2", [0.0], [1.5], 30, solve, nudges=100)
    assert bl2.failed_at is None and bl2.nudged_steps >= 1
    values = np.ravel(bl2.values)
    assert not np.any((values > 0.49) & (values < 0.515))
    assert abs(values[9] - 0.5) > 1e-9  # the step's value changed
    assert values[-1] == pytest.approx(1.5)  # the remaining-step rule still reaches the target


def test_bl2_gives_up_after_its_nudges():
    res = walk("bl2", [0.0], [1.5], 30, lambda k, v, n: None if k == 3 else "ok", nudges=7)
    assert res.failed_at == 3 and res.nudges == 7


def test_region_refiner_samples_base_goals_inside_the_reach_region(door):
    ap = Planner(door).action_problem(0, start=DOOR_START)
    mp = ap.problem
    region = door.object("door").regions["reach"]
    assert mp.scene.base_region == region
    request = GoalRequest(mp, None, np.random.default_rng(5), ap.weights, Deadline(20.0))
    refiner = RegionGoal(max_solutions=3, max_tries=300)
    for _ in range(50):
        q = refiner.seed(request, request.rng)
        assert region.contains(*q[mp.akr.base_dofs])
    request = GoalRequest(mp, None, np.random.default_rng(5), ap.weights, Deadline(20.0))
    goals = refiner.select_goals(request).goals
    assert goals and all(region.contains(*g[mp.akr.base_dofs]) for g in goals)
    q = goals[0]
    from smmp.goals import goal_reached

    assert goal_reached(mp.akr, q, mp.goal) and not mp.akr.compiled.in_collision(q)
    again = RegionGoal(max_solutions=3, max_tries=300).select_goals(
        GoalRequest(mp, None, np.random.default_rng(5), ap.weights, Deadline(20.0))).goals[0]
    np.testing.assert_array_equal(q, again)


def test_place_uses_the_final_region(door):
    from smmp.actions import base_region

    obj = door.object("door")
    assert base_region(obj, Action("place-akr", "door", "opened")) == obj.regions["final"]
