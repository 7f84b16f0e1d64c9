"""Numerical IK on the AKR and the goal-configuration sampler (paper Alg. 3).

``solve_ik`` minimises ``||h_chain(q)||^2 + ||f_task(q) - g||^2`` within joint limits by
damped least squares. ``sample_goal_configurations`` runs it from seeded random starts
and keeps the in-limit, in-tolerance, collision-free solutions; plan refinement, the
baselines and single-action goal selection all draw their goals from it.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from smmp import angles
from smmp.goals import goal_reached, task_residual
from smmp.kinematics.collision import close_pairs, distance_rows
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
        rc, Jc = akr.chain_terms(q)
        r, J = np.concatenate([rc, r]), np.vstack([Jc, J])
    return r, J


def _tight(goal: TaskGoal, margin: float) -> TaskGoal:
    import dataclasses

    changes = {"tolerance": goal.tolerance * margin}
    if hasattr(goal, "angle_tolerance"):
        changes["angle_tolerance"] = goal.angle_tolerance * margin
    return dataclasses.replace(goal, **changes)


def solve_ik(akr, goal: TaskGoal, q0: np.ndarray, settings: IKSettings = IKSettings(),
             active: np.ndarray | None = None, collision_margin: float | None = None,
             resting: tuple[int, ...] = ()) -> tuple[np.ndarray, bool]:
    """Damped least squares from ``q0``; ``active`` masks the joints IK may move.

    With ``collision_margin``, pairs closer than it join the least-squares problem as
    hinge rows pushing them apart (weight ``collision_weight``); a solution must then be
    clear of every pair by the margin as well — but ``resting`` pairs (a placed object on
    its support) by 0 only.
    """
    margins = None
    if collision_margin is not None:
        margins = np.full(len(akr.compiled.pair_names), float(collision_margin))
        margins[list(resting)] = 0.0
    lo, hi = akr.compiled.lower, akr.compiled.upper
    heading = _full_turn_heading(akr)
    q = _into(np.asarray(q0, dtype=float).copy(), heading, lo, hi)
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
        # once per iteration (q is the same below), the chain part from the residual at hand
        chain = r[: akr.chain_dim]
        converged = (not len(chain) or np.max(np.abs(chain)) <= settings.chain_tol) and goal_reached(akr, q, tight)
        if collision_margin is not None and (avoiding or converged):
            avoiding = True  # collisions are only pushed apart near a solution: cheaper
            d, Jd, ids = distance_rows(akr.compiled, q, collision_margin)
            close = d < margins[ids]
            if np.any(close):
                clear = False
                w = settings.collision_weight
                r = np.concatenate([r, w * (d[close] - margins[ids][close])])
                J = np.vstack([J, w * Jd[close]])
        if clear and converged:
            return q, True
        Ja = J[:, mask]
        dq = -Ja.T @ np.linalg.solve(Ja @ Ja.T + settings.damping * np.eye(len(r)), r)
        dq *= min(1.0, settings.step_limit / max(1e-12, np.max(np.abs(dq))))
        q[mask] += dq
        _into(q, heading, lo, hi)  # a full-turn heading wraps round, as the base does; the rest clips
    if collision_margin is not None and not _clear(akr, q, collision_margin, margins, bool(resting)):
        return q, False
    return q, _converged(akr, q, tight, settings)


def into_limits(akr, q) -> np.ndarray:
    """``q`` within the joint limits: the base's heading turned by whole turns into its
    limits when they span a full turn (``smmp.actions.heading_window``), every joint clipped."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    return _into(np.asarray(q, dtype=float).copy(), _full_turn_heading(akr), lo, hi)


def _full_turn_heading(akr) -> int | None:
    """Index of the base heading when its limits span a full turn (it wraps), else None."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    k = akr.base_dof("base_yaw")
    return k if k is not None and hi[k] - lo[k] >= 2 * np.pi - 1e-9 else None


def _into(q: np.ndarray, heading: int | None, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """:func:`into_limits` in place, the wrapping heading's index found once by the caller."""
    if heading is not None:
        q[heading] = lo[heading] + np.mod(q[heading] - lo[heading], 2 * np.pi)
    np.clip(q, lo, hi, out=q)
    return q


def _clear(akr, q, margin: float, margins: np.ndarray, relaxed: bool) -> bool:
    """Every pair at least its own margin away (``margins``: per pair, at most ``margin``;
    without ``relaxed`` pairs, all equal to it: coal's own margin test decides)."""
    if not akr.compiled.in_collision(q, margin):
        return True
    if not relaxed:
        return False
    res = close_pairs(akr.compiled, q, margin)
    return not np.any(res.distance < margins[res.pair_ids])


def _converged(akr, q, goal, settings) -> bool:
    if akr.chain_dim > 0 and np.max(np.abs(akr.chain_residual(q))) > settings.chain_tol:
        return False
    return goal_reached(akr, q, goal)


def base_seeder(akr, q_ref: np.ndarray, target_xy, reach: tuple[float, float],
                fixed: dict[int, float] | None = None,
                free_pose: Callable[[float, float, float], bool] | None = None,
                arm_spread: float | None = 0.3, tries: int = 100,
                near: tuple[float, float, float] | None = None,
                near_spread: tuple[float, float] = (0.3, 0.6),
                arm_uniform: float = 0.5) -> Callable[[np.random.Generator], np.ndarray]:
    """IK seeds: the base uniformly in an annulus around ``target_xy`` facing anywhere (a
    floating base at any height within its limits, level), or
    (half of the seeds, when ``near`` is given) normally spread around the base pose
    ``near``; in either case a pose ``free_pose`` accepts, when given (up to ``tries``
    draws). The arm: for a share ``arm_uniform`` of the seeds uniform over its range (within
    [−π, π]), so that every IK branch (shoulder left or right, elbow up or down, wrist
    flipped) and targets far from the home pose (a handle at 0.3 m) are reached; the others
    at ``q_ref`` plus normal noise of ``arm_spread`` rad (uniform for all when None);
    ``fixed`` joints (index -> value) set."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    bx, by = akr.base_dofs[0], akr.base_dofs[1]
    byaw, bz = akr.base_dof("base_yaw"), akr.base_dof("base_z")
    arm = np.asarray(akr.arm_dofs)
    fixed = dict(fixed or {})

    def draw(rng: np.random.Generator):
        if near is not None and rng.random() < 0.5:  # around the carried-along base pose
            xy = np.asarray(near[:2]) + rng.normal(0.0, near_spread[0], 2)
            return xy, angles.wrap(near[2] + rng.normal(0.0, near_spread[1]))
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
        if bz is not None:  # a floating base: any height of its flight envelope
            q[bz] = rng.uniform(lo[bz], hi[bz])
        if arm_spread is None or rng.random() < arm_uniform:
            q[arm] = rng.uniform(np.maximum(lo[arm], -np.pi), np.minimum(hi[arm], np.pi))
        else:
            q[arm] = np.clip(q_ref[arm] + rng.normal(0.0, arm_spread, len(arm)), lo[arm], hi[arm])
        for i, v in fixed.items():
            q[i] = v
        return q

    return seed


@dataclass(frozen=True)
class GoalSampling:
    """What goal sampling found and why the other tries gave nothing, by cause:
    ``did not converge``, ``collided with NAME`` (the pair's other side), or a cause the
    caller's ``accept`` gave (``base unreachable``, ...)."""

    tries: int
    solutions: int
    causes: Mapping[str, int] = field(default_factory=dict)
    out_of_time: bool = False  # sampling stopped at the deadline

    def describe(self) -> str:
        """``300 tries: 212 did not converge, 61 collided (most with table_b), 27 base unreachable``."""
        collided = {k[len(COLLIDED):]: v for k, v in self.causes.items() if k.startswith(COLLIDED)}
        parts = [(v, k) for k, v in self.causes.items() if not k.startswith(COLLIDED)]
        if collided:
            most = max(collided, key=collided.get)
            parts.append((sum(collided.values()), f"collided (most with {most})"))
        text = ", ".join(f"{v} {k}" for v, k in sorted(parts, key=lambda p: -p[0]))
        return (f"{self.tries} tries, {self.solutions} goals" + (f": {text}" if text else "")
                + ("; stopped when the time budget ran out" if self.out_of_time else ""))


COLLIDED = "collided with "


def _failure_cause(akr, q, goal, settings: IKSettings, margin: float) -> str:
    """Why an IK solve failed: it did not reach the goal, or reached it in collision."""
    if not _converged(akr, q, _tight(goal, settings.goal_margin), settings):
        return "did not converge"
    pairs = akr.compiled.colliding_pairs(q, margin)
    if not pairs:
        return "did not converge"
    robot = set(akr.compiled.geom_owner) - set(akr.compiled.static_names)
    a, b = pairs[0]
    other = b if a in robot else a
    return COLLIDED + other.split("/")[0]


def sample_goal_configurations(akr, goal: TaskGoal, seeder, rng: np.random.Generator, *,
                               max_solutions: int, max_tries: int, collision_margin: float = 0.0,
                               settings: IKSettings = IKSettings(), deadline: Deadline | None = None,
                               accept: Callable[[np.ndarray], str] | None = None,
                               enough: int = 0, patience: int = 0,
                               resting: tuple[int, ...] = ()) -> tuple[list[np.ndarray], GoalSampling]:
    """Collision-free goal configurations, at most ``max_solutions``, and a
    :class:`GoalSampling` report of why the other tries failed.

    ``accept(q)`` returns the empty string to keep a solution, else the cause it is
    rejected for. With ``patience``, sampling also stops after that many tries once
    ``enough`` solutions are found: where goals are rare, a few are worth more than the
    time to find many."""
    out: list[np.ndarray] = []
    causes: Counter = Counter()
    tries, out_of_time = 0, False
    while len(out) < max_solutions and tries < max_tries:
        if patience and tries >= patience and len(out) >= max(1, enough):
            break
        if deadline is not None and deadline.expired():
            out_of_time = True
            break
        tries += 1
        q, ok = solve_ik(akr, goal, seeder(rng), settings, collision_margin=collision_margin, resting=resting)
        if not ok:
            causes[_failure_cause(akr, q, goal, settings, collision_margin)] += 1
            continue
        why = accept(q) if accept is not None else ""
        if why:
            causes[why] += 1
            continue
        out.append(q)
    return out, GoalSampling(tries, len(out), dict(causes), out_of_time)


def weighted_distance(q_from: np.ndarray, q_to: np.ndarray, weights: np.ndarray) -> float:
    return float(np.sum(weights * np.abs(np.asarray(q_to) - np.asarray(q_from))))
