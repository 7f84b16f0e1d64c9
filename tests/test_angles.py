"""Angles are wrapped wherever a yaw enters: the start region, --start, IK seeds."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from smmp import Failure, Planner, angles
from smmp.motion import Trajectory

finite = st.floats(-1e6, 1e6, allow_nan=False)


@given(finite)
def test_wrap_lands_in_the_half_open_turn_and_keeps_the_heading(a):
    w = angles.wrap(a)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-6) and math.isclose(math.sin(w), math.sin(a), abs_tol=1e-6)


@given(finite, finite)
def test_turn_is_the_short_way_between_two_headings(a, b):
    t = angles.turn(b - a)
    assert -math.pi <= t < math.pi
    assert math.isclose(math.cos(a + t), math.cos(b), abs_tol=1e-6) and math.isclose(math.sin(a + t), math.sin(b), abs_tol=1e-6)


@given(finite, st.floats(-math.pi, math.pi), st.floats(0.0, 2 * math.pi))
def test_within_is_periodic(a, lo, width):
    assert angles.within(a, lo, lo + width) == angles.within(a + 2 * math.pi, lo, lo + width)


def test_within_an_interval_across_pi():
    assert angles.within(-3.1, 3.0, 3.3) and angles.within(3.1, 3.0, 3.3) and not angles.within(0.0, 3.0, 3.3)


def test_a_start_yaw_of_pi_as_users_write_it_is_inside_the_yaw_limits():
    """A start yaw of 3.1416 (just above pi) used to end as a joint-limit violation of 7e-6."""
    ap = Planner("kitchen_drawer").action_problem(0, start=(0.5, 0.3, 3.1416))
    c = ap.problem.akr.compiled
    q0 = ap.problem.q_start
    assert np.all(q0 >= c.lower) and np.all(q0 <= c.upper)
    verdict = Planner.validate(ap, Trajectory(c.joint_names, np.repeat(q0[None], 3, axis=0)))
    assert verdict.failure is Failure.GOAL  # not LIMITS: the stationary trajectory only misses the goal


def test_ik_turns_the_heading_across_the_edge_of_its_full_turn_window():
    """Each action's yaw limits are a full turn centred on its start heading. A goal heading
    just past the window's edge is the same heading as one just inside its other edge: IK
    from a seed at the near edge must wrap round to it, as the base can, not stop at the
    edge (a place behind the robot found no goal at all while IK clipped the heading)."""
    from smmp.ik import base_seeder, sample_goal_configurations, solve_ik
    from smmp.goals import goal_reached

    planner = Planner("kitchen_drawer")
    ap = planner.action_problem(0, start=(0.5, 0.3, 0.0))
    akr, goal = ap.problem.akr, ap.problem.goal
    seeder = base_seeder(akr, ap.problem.q_start, ap.target_xy, ap.seed_reach, ap.fixed)
    found, _ = sample_goal_configurations(akr, goal, seeder, np.random.default_rng(0), max_solutions=1, max_tries=300)
    yaw = akr.base_dof("base_yaw")
    q_goal = found[0]
    # start facing so that q_goal's heading lies 0.1 rad past the window's upper edge
    start_yaw = angles.wrap(q_goal[yaw] - math.pi - 0.1)
    ap2 = planner.action_problem(0, start=(0.5, 0.3, start_yaw))
    akr2 = ap2.problem.akr
    lo, hi = akr2.compiled.lower[yaw], akr2.compiled.upper[yaw]
    seed = q_goal.copy()
    seed[yaw] = hi - 0.1  # 0.2 rad short of the goal heading, on the near side of the edge
    only_heading = np.zeros(len(seed), bool)
    only_heading[yaw] = True  # the rest is at the goal: the heading alone has to get there
    q, ok = solve_ik(akr2, goal, seed, active=only_heading)
    assert ok and goal_reached(akr2, q, goal)
    assert lo <= q[yaw] <= hi
    assert math.isclose(math.cos(q[yaw] - q_goal[yaw]), 1.0, abs_tol=1e-3)
