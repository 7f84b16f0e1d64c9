"""Stationary, Interpolated and A*-based initial trajectories for the A-Space.

Each returns ``(T, n)`` waypoints from ``problem.q_start`` to ``query.q_goal`` (the goal
configuration chosen by the refiner). None of them is collision-free or constraint-
satisfying in general; they only place the optimiser in a good basin.
"""

from __future__ import annotations

import numpy as np

from smmp.motion import InitialGuess, MotionProblem, MotionQuery


def linear(q_a: np.ndarray, q_b: np.ndarray, waypoints: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, waypoints)[:, None]
    return (1.0 - s) * q_a[None, :] + s * q_b[None, :]


class Stationary:
    """Every waypoint equals the start (the optimiser must find the whole motion)."""

    def initial_trajectory(self, problem: MotionProblem, query: MotionQuery, waypoints: int) -> InitialGuess:
        return InitialGuess(np.repeat(problem.q_start[None, :], waypoints, axis=0))


class Interpolated:
    """Straight line in joint space from start to goal."""

    def initial_trajectory(self, problem: MotionProblem, query: MotionQuery, waypoints: int) -> InitialGuess:
        return InitialGuess(linear(problem.q_start, query.q_goal, waypoints))
