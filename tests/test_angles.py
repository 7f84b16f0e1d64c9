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
