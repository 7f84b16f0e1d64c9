"""What a refiner is asked: choose the goal configuration of the next action.

A :class:`GoalRequest` carries the action's motion problem, a seeded sampler of IK seeds
and, for look-ahead refiners (paper Alg. 2), ``next_request``: given a candidate goal of
this action it returns the request of the following action in the world that candidate
leads to (or None past the end of the plan). Refiners are plugins; this module is the
plain-data contract between them and the orchestrator.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Protocol

import numpy as np

from smmp.ik import IKSettings, sample_goal_configurations
from smmp.motion import Deadline, MotionProblem


@dataclass
class GoalRequest:
    problem: MotionProblem
    seeder: Callable[[np.random.Generator], np.ndarray]
    rng: np.random.Generator
    weights: np.ndarray  # per AKR DoF: cost of travel (REFERENCE: base [2, 2, 0.5], arm [5, 1, ...])
    deadline: Deadline
    next_request: Optional[Callable[[np.ndarray], Optional["GoalRequest"]]] = None


class Refiner(Protocol):
    def select_goal(self, request: GoalRequest) -> np.ndarray | None:
        """A goal configuration for ``request.problem`` or None when none was found."""


def candidate_goals(request: GoalRequest, count: int, max_tries: int, margin: float) -> list[np.ndarray]:
    """Valid (in-limit, in-tolerance, collision-free) goals whose base the grid can reach."""
    problem = request.problem
    akr = problem.akr
    start_xy = problem.q_start[akr.base_dofs[:2]]
    grid = problem.grid

    def reachable(q: np.ndarray) -> bool:
        return grid is None or grid.reachable(start_xy, q[akr.base_dofs[:2]])

    found, _ = sample_goal_configurations(
        akr, problem.goal, request.seeder, request.rng, max_solutions=count, max_tries=max_tries,
        collision_margin=margin, settings=IKSettings(), deadline=request.deadline, accept=reachable)
    return found
