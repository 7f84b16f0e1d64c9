"""Numerical IK on the AKR and the goal-configuration sampler (paper Alg. 3).

``solve_ik`` minimises ``||h_chain(q)||^2 + ||f_task(q) - g||^2`` within joint limits by
damped least squares. ``sample_goal_configurations`` runs it from seeded random starts
and keeps the in-limit, in-tolerance, collision-free solutions; plan refinement, the
baselines and single-action goal selection all draw their goals from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from smmp.goals import goal_reached, task_residual
from smmp.motion import Deadline, TaskGoal


@dataclass(frozen=True)
class IKSettings:
    max_iterations: int = 80
    damping: float = 1e-4
    step_limit: float = 0.4  # max-abs joint change per iteration (rad or m)
    chain_tol: float = 1e-3  # below the validator's tolerance, so goals validate
    goal_margin: float = 0.5  # solutions must reach the goal within this fraction of its tolerance


def _stacked(akr, q, goal):
    r, J = task_residual(akr, q, goal)
    if akr.chain is not None:
        rc, Jc = akr.chain_residual(q), akr.chain_jacobian(q)
        r, J = np.concatenate([rc, r]), np.vstack([Jc, J])
    return r, J


def _tight(goal: TaskGoal, margin: float) -> TaskGoal:
    import dataclasses

    changes = {"tolerance": goal.tolerance * margin}
    if hasattr(goal, "angle_tolerance"):
        changes["angle_tolerance"] = goal.angle_tolerance * margin
    return dataclasses.replace(goal, **changes)


def solve_ik(akr, goal: TaskGoal, q0: np.ndarray, settings: IKSettings = IKSettings(),
             active: np.ndarray | None = None) -> tuple[np.ndarray, bool]:
    """Damped least squares from ``q0``; ``active`` masks the joints IK may move."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    q = np.clip(np.asarray(q0, dtype=float).copy(), lo, hi)
    mask = np.ones(len(q), bool) if active is None else np.asarray(active, bool)
    tight = _tight(goal, settings.goal_margin)
    for _ in range(settings.max_iterations):
        r, J = _stacked(akr, q, goal)
        if _converged(akr, q, tight, settings):
            return q, True
        Ja = J[:, mask]
        dq = -Ja.T @ np.linalg.solve(Ja @ Ja.T + settings.damping * np.eye(len(r)), r)
        dq *= min(1.0, settings.step_limit / max(1e-12, np.max(np.abs(dq))))
        q[mask] = np.clip(q[mask] + dq, lo[mask], hi[mask])
    return q, _converged(akr, q, tight, settings)


def _converged(akr, q, goal, settings) -> bool:
    if akr.chain is not None and np.max(np.abs(akr.chain_residual(q))) > settings.chain_tol:
        return False
    return goal_reached(akr, q, goal)


def base_seeder(akr, q_ref: np.ndarray, target_xy, reach: tuple[float, float],
                fixed: dict[int, float] | None = None) -> Callable[[np.random.Generator], np.ndarray]:
    """Seeds with the base uniformly in an annulus around ``target_xy`` facing anywhere,
    arm joints uniform within limits, and ``fixed`` joints (index -> value) set."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    bx, by, byaw = akr.base_dofs[:3] if len(akr.base_dofs) == 3 else (akr.base_dofs[0], akr.base_dofs[1], None)
    arm = np.asarray(akr.arm_dofs)
    fixed = dict(fixed or {})

    def seed(rng: np.random.Generator) -> np.ndarray:
        q = np.array(q_ref, dtype=float)
        r = rng.uniform(*reach)
        a = rng.uniform(-np.pi, np.pi)
        q[bx] = target_xy[0] + r * np.cos(a)
        q[by] = target_xy[1] + r * np.sin(a)
        if byaw is not None:
            q[byaw] = rng.uniform(-np.pi, np.pi)
        q[arm] = rng.uniform(np.maximum(lo[arm], -np.pi), np.minimum(hi[arm], np.pi))
        for i, v in fixed.items():
            q[i] = v
        return q

    return seed


def sample_goal_configurations(akr, goal: TaskGoal, seeder, rng: np.random.Generator, *,
                               max_solutions: int, max_tries: int, collision_margin: float = 0.0,
                               settings: IKSettings = IKSettings(), deadline: Deadline | None = None,
                               accept: Callable[[np.ndarray], bool] | None = None) -> tuple[list[np.ndarray], int]:
    """Collision-free goal configurations, at most ``max_solutions``; returns (solutions, tries)."""
    out: list[np.ndarray] = []
    tries = 0
    while len(out) < max_solutions and tries < max_tries:
        if deadline is not None and deadline.expired():
            break
        tries += 1
        q, ok = solve_ik(akr, goal, seeder(rng), settings)
        if not ok or akr.compiled.in_collision(q, collision_margin):
            continue
        if accept is not None and not accept(q):
            continue
        out.append(q)
    return out, tries


def weighted_distance(q_from: np.ndarray, q_to: np.ndarray, weights: np.ndarray) -> float:
    return float(np.sum(weights * np.abs(np.asarray(q_to) - np.asarray(q_from))))
