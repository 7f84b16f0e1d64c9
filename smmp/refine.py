"""What a refiner is asked: choose the goal configuration of the next action.

A :class:`GoalRequest` carries the action's motion problem, a seeded sampler of IK seeds
and, for look-ahead refiners (paper Alg. 2), ``next_request``: given a candidate goal of
this action it returns the request of the following action in the world that candidate
leads to (or None past the end of the plan). Refiners are plugins; this module is the
plain-data contract between them and the orchestrator.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Optional, Protocol

import numpy as np

from smmp.ik import GoalSampling, IKSettings, sample_goal_configurations, solve_ik
from smmp.kinematics.collision import close_pairs
from smmp.motion import Deadline, MotionProblem


ENOUGH_GOALS = 2  # after a third of the tries, this many goals suffice


@dataclass(frozen=True, eq=False)
class GoalRequest:
    """What a refiner is asked. ``rng`` is the request's own seeded scratch generator."""

    problem: MotionProblem
    seeder: Callable[[np.random.Generator], np.ndarray] | None
    rng: np.random.Generator
    weights: np.ndarray  # per AKR DoF: cost of travel (docs/reference-setup.md: base [2, 2, 0.5], arm [5, 1, ...])
    deadline: Deadline
    next_request: Optional[Callable[[np.ndarray], Optional["GoalRequest"]]] = None
    reference: np.ndarray | None = None  # where travel to a goal is measured from (None: the start)
    # configurations likely to be goals here, for a refiner that wants them: the goals of this
    # action the previous one's look-ahead sampled (in worlds that differ from this one where
    # the previous action ended), and ``carried()``, the one carried along with a held object
    # (None when there is none; computed on demand, a collision query); hints, goals only once
    # known_goals has solved them again in this world
    known: tuple[np.ndarray, ...] = ()
    carried: Optional[Callable[[], Optional[np.ndarray]]] = None

    @property
    def origin(self) -> np.ndarray:
        """The configuration a goal's travel is measured from: ``reference``, else the start
        (smmp.actions.ActionProblem.reference: an empty hand's approach from the tucked arm)."""
        return self.problem.q_start if self.reference is None else self.reference


@dataclass(frozen=True, eq=False)
class GoalSelection:
    """A refiner's answer: goal configurations best first (empty: none found), and what
    the refiner wants to report (tries, solutions, layers looked ahead)."""

    goals: tuple[np.ndarray, ...]
    info: Mapping[str, Any] = field(default_factory=dict)
    why_none: str = ""  # when ``goals`` is empty: why, for the plan's failure reason
    # valid goals of the next action the look-ahead sampled (in the worlds these goals lead
    # to); the orchestrator hands them to the next action's request as ``known``
    next_goals: tuple[np.ndarray, ...] = ()


class Refiner(Protocol):
    def select_goals(self, request: GoalRequest) -> GoalSelection:
        """Goal configurations for ``request.problem``, best first.

        The orchestrator plans to the first and falls back to the next ones when motion
        planning fails (``PlanningSettings.goal_tries``)."""


def base_clear(akr, q: np.ndarray, clearance: float) -> bool:
    """The base body at least ``clearance`` from every static obstacle (room to manoeuvre)."""
    if clearance <= 0:
        return True
    res = close_pairs(akr.compiled, q, clearance)
    return not np.any(akr.compiled.static_pair_mask({akr.base_link})[res.pair_ids])


def candidate_goals(request: GoalRequest, count: int, max_tries: int, margin: float,
                    base_clearance: float = 0.0) -> tuple[list[np.ndarray], GoalSampling]:
    """Valid (in-limit, in-tolerance, collision-free) goals whose base the grid can reach
    and whose base body keeps ``base_clearance`` from obstacles, and the sampling report."""
    problem = request.problem
    return sample_goal_configurations(
        problem.akr, problem.goal, request.seeder, request.rng, max_solutions=count, max_tries=max_tries,
        collision_margin=margin, settings=IKSettings(), deadline=request.deadline,
        accept=_acceptance(request, base_clearance), enough=ENOUGH_GOALS, patience=max_tries // 3,
        resting=problem.resting_pairs)


def known_goals(request: GoalRequest, margin: float, base_clearance: float = 0.0,
                carried: bool = True) -> list[np.ndarray]:
    """Goals of this world from the request's ``known`` ones and (with ``carried``) its
    carried configuration, each the seed of an IK solve and kept by the tests
    :func:`candidate_goals` applies: a hint from another world is off by what differs there
    (the grasp the previous action ended with moves the chain, an object it placed, the
    start the grid is searched from), and a valid one returns at once."""
    problem = request.problem
    akr = problem.akr
    accept = _acceptance(request, base_clearance)
    along = request.carried() if carried and request.carried is not None else None
    out = []
    for hint in request.known + ((along,) if along is not None else ()):
        if len(hint) != akr.compiled.nq:
            continue
        q, ok = solve_ik(akr, problem.goal, hint, IKSettings(), collision_margin=margin, resting=problem.resting_pairs)
        if ok and not accept(q):
            out.append(q)
    return out


def _acceptance(request: GoalRequest, base_clearance: float) -> Callable[[np.ndarray], str]:
    """The test a valid goal must also pass (empty string) or the cause it fails by: its base
    reachable on the grid from the start and ``base_clearance`` from obstacles."""
    problem = request.problem
    akr = problem.akr
    start_xy = problem.q_start[akr.base_dofs[:2]]
    grid = problem.scene.grid

    def accept(q: np.ndarray) -> str:
        if grid is not None and not grid.reachable(start_xy, q[akr.base_dofs[:2]]):
            return "base unreachable"
        if not base_clear(akr, q, base_clearance):
            return "base too close to an obstacle"
        return ""

    return accept
