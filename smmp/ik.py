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
from smmp.kinematics.collision import distance_rows
from smmp.motion import Deadline, TaskGoal


@dataclass(frozen=True)
class IKSettings:
    max_iterations: int = 80
    damping: float = 1e-4
    step_limit: float = 0.4  # max-abs joint change per iteration (rad or m)
    chain_tol: float = 1e-3  # below the validator's tolerance, so goals validate
    goal_margin: float = 0.5  # solutions must reach the goal within this fraction of its tolerance
    collision_weight: float = 1.0  # of the hinge rows pushing close pairs apart
    stall_iterations: int = 12  # give up after this many iterations without 1% progress


def _stacked(akr, q, goal):
    r, J = task_residual(akr, q, goal)
    if akr.chain_dim > 0:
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
             active: np.ndarray | None = None, collision_margin: float | None = None) -> tuple[np.ndarray, bool]:
    """Damped least squares from ``q0``; ``active`` masks the joints IK may move.

    With ``collision_margin``, pairs closer than it join the least-squares problem as
    hinge rows pushing them apart (weight ``collision_weight``); a solution must then be
    clear of every pair by the margin as well.
    """
    lo, hi = akr.compiled.lower, akr.compiled.upper
    q = np.clip(np.asarray(q0, dtype=float).copy(), lo, hi)
    mask = np.ones(len(q), bool) if active is None else np.asarray(active, bool)
    tight = _tight(goal, settings.goal_margin)
    avoiding = False
    best, since = np.inf, 0
    for _ in range(settings.max_iterations):
        r, J = _stacked(akr, q, goal)
        norm = float(np.linalg.norm(r))
        if norm < 0.99 * best:
            best, since = norm, 0
        else:
            since += 1
            if since >= settings.stall_iterations:
                break  # no progress: a local minimum away from the goal
        clear = True
        if collision_margin is not None and (avoiding or _converged(akr, q, tight, settings)):
            avoiding = True  # collisions are only pushed apart near a solution: cheaper
            d, Jd, _ = distance_rows(akr.compiled, q, collision_margin)
            if len(d):
                clear = False
                w = settings.collision_weight
                r, J = np.concatenate([r, w * (d - collision_margin)]), np.vstack([J, w * Jd])
        if clear and _converged(akr, q, tight, settings):
            return q, True
        Ja = J[:, mask]
        dq = -Ja.T @ np.linalg.solve(Ja @ Ja.T + settings.damping * np.eye(len(r)), r)
        dq *= min(1.0, settings.step_limit / max(1e-12, np.max(np.abs(dq))))
        q[mask] = np.clip(q[mask] + dq, lo[mask], hi[mask])
    if collision_margin is not None and akr.compiled.in_collision(q, collision_margin):
        return q, False
    return q, _converged(akr, q, tight, settings)


def _converged(akr, q, goal, settings) -> bool:
    if akr.chain_dim > 0 and np.max(np.abs(akr.chain_residual(q))) > settings.chain_tol:
        return False
    return goal_reached(akr, q, goal)


def base_seeder(akr, q_ref: np.ndarray, target_xy, reach: tuple[float, float],
                fixed: dict[int, float] | None = None,
                free_pose: Callable[[float, float, float], bool] | None = None,
                arm_spread: float | None = 0.3, tries: int = 100,
                near: tuple[float, float, float] | None = None,
                near_spread: tuple[float, float] = (0.3, 0.6)) -> Callable[[np.random.Generator], np.ndarray]:
    """IK seeds: the base uniformly in an annulus around ``target_xy`` facing anywhere, or
    (half of the seeds, when ``near`` is given) normally spread around the base pose
    ``near``; in either case a pose ``free_pose`` accepts, when given (up to ``tries``
    draws). The arm at ``q_ref`` plus normal noise of ``arm_spread`` rad (uniform within
    limits when None); ``fixed`` joints (index -> value) set."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    bx, by = akr.base_dofs[0], akr.base_dofs[1]
    byaw = akr.base_dofs[2] if len(akr.base_dofs) == 3 else None
    arm = np.asarray(akr.arm_dofs)
    fixed = dict(fixed or {})

    def draw(rng: np.random.Generator):
        if near is not None and rng.random() < 0.5:  # around the carried-along base pose
            xy = np.asarray(near[:2]) + rng.normal(0.0, near_spread[0], 2)
            return xy, float(np.clip(near[2] + rng.normal(0.0, near_spread[1]), -np.pi, np.pi))
        r, a = rng.uniform(*reach), rng.uniform(-np.pi, np.pi)
        xy = np.asarray(target_xy, dtype=float) + r * np.array([np.cos(a), np.sin(a)])
        return xy, rng.uniform(-np.pi, np.pi)

    def seed(rng: np.random.Generator) -> np.ndarray:
        q = np.array(q_ref, dtype=float)
        for _ in range(tries):
            xy, yaw = draw(rng)
            if free_pose is None or free_pose(xy[0], xy[1], yaw):
                break
        q[bx], q[by] = xy
        if byaw is not None:
            q[byaw] = yaw
        if arm_spread is None:
            q[arm] = rng.uniform(np.maximum(lo[arm], -np.pi), np.minimum(hi[arm], np.pi))
        else:
            q[arm] = np.clip(q_ref[arm] + rng.normal(0.0, arm_spread, len(arm)), lo[arm], hi[arm])
        for i, v in fixed.items():
            q[i] = v
        return q

    return seed


def sample_goal_configurations(akr, goal: TaskGoal, seeder, rng: np.random.Generator, *,
                               max_solutions: int, max_tries: int, collision_margin: float = 0.0,
                               settings: IKSettings = IKSettings(), deadline: Deadline | None = None,
                               accept: Callable[[np.ndarray], bool] | None = None,
                               enough: int = 0, patience: int = 0) -> tuple[list[np.ndarray], int]:
    """Collision-free goal configurations, at most ``max_solutions``; returns (solutions, tries).

    With ``patience``, sampling also stops after that many tries once ``enough`` solutions
    are found: where goals are rare, a few are worth more than the time to find many."""
    out: list[np.ndarray] = []
    tries = 0
    while len(out) < max_solutions and tries < max_tries:
        if patience and tries >= patience and len(out) >= max(1, enough):
            break
        if deadline is not None and deadline.expired():
            break
        tries += 1
        q, ok = solve_ik(akr, goal, seeder(rng), settings, collision_margin=collision_margin)
        if not ok:
            continue
        if accept is not None and not accept(q):
            continue
        out.append(q)
    return out, tries


def weighted_distance(q_from: np.ndarray, q_to: np.ndarray, weights: np.ndarray) -> float:
    return float(np.sum(weights * np.abs(np.asarray(q_to) - np.asarray(q_from))))
