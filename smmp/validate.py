"""The validator: one strict, backend-independent judgement of every trajectory.

A trajectory succeeds when it starts at the start configuration, stays within joint
limits, keeps the chain constraint, is collision-free when checked densely between
waypoints, and reaches the task goal. Tolerances (see docs/validation.md):

* joint limits: ``LIMIT_TOL`` rad or m beyond a limit;
* chain constraint ``h_chain``: max-abs component at most ``CHAIN_TOL`` at every waypoint
  and ``CHAIN_TOL_DENSE`` at interpolated samples (linear interpolation between two
  constraint-satisfying waypoints drifts to second order in the step);
* collision: no pair with signed distance below zero at any sample, where samples are
  spaced so that no link frame moves more than ``resolution`` (half the safety distance,
  at most 2 cm) between two of them; a placed object and its support (resting contact,
  ``MotionProblem.resting_pairs``) may touch, down to ``RESTING_TOLERANCE``;
* goal: the task goal's own tolerance at the last waypoint.
"""

from __future__ import annotations

import hashlib
import weakref
from dataclasses import dataclass, field, replace
from typing import Iterator

import numpy as np
import pinocchio as pin

from smmp.goals import goal_error, goal_reached
from smmp.kinematics.collision import pair_distances
from smmp.motion import Failure, MotionProblem, Trajectory

LIMIT_TOL = 1e-6
START_TOL = 1e-6
CHAIN_TOL = 5e-3
CHAIN_TOL_DENSE = 2e-2
MAX_RESOLUTION = 0.02
RESTING_TOLERANCE = 0.002  # m: a placed object may sink this far into its support (contact, not collision)


@dataclass(frozen=True)
class Validation:
    """The verdict: success, or the :class:`~smmp.motion.Failure` kind and its text;
    ``checks`` records what was measured (samples, worst chain error, goal error)."""

    success: bool
    failure: Failure | None = None
    reason: str = ""
    checks: dict = field(default_factory=dict)


def _fail(failure: Failure, reason: str, checks: dict | None = None) -> Validation:
    return Validation(False, failure, reason, checks or {})


def sampling_resolution(safety_distance: float) -> float:
    """Largest motion of any link frame between two dense samples: half the safety
    distance, at most ``MAX_RESOLUTION`` (the one home of this rule)."""
    return min(MAX_RESOLUTION, 0.5 * safety_distance) if safety_distance > 0 else MAX_RESOLUTION


def _frame_positions(model, data, q) -> np.ndarray:
    pin.framesForwardKinematics(model, data, q)
    return np.array([f.translation for f in data.oMf])


def colliding_pair_ids(compiled, q, resting: tuple[int, ...] = ()) -> list[int] | None:
    """Indices of the pairs colliding at ``q`` (signed distance below zero), or None when
    nothing collides; ``resting`` pairs (resting contact) collide only deeper than
    ``RESTING_TOLERANCE``. Empty (not None) when coal reports a collision it names no pair for."""
    if not compiled.in_collision(q, 0.0):
        return None
    return _named(compiled, q, resting)


def colliding_samples(compiled, Q: np.ndarray, resting: tuple[int, ...] = ()) -> Iterator[tuple[int, list[int]]]:
    """``(i, ids)`` for each row ``i`` of ``Q`` where something collides, in order, with the
    pairs as :func:`colliding_pair_ids` gives them. All rows are tested at once
    (:meth:`~smmp.kinematics.compile.CompiledModel.in_collision_many`); only those that
    collide are looked at one by one."""
    for i in np.flatnonzero(compiled.in_collision_many(Q)).tolist():
        ids = _named(compiled, Q[i], resting)
        if ids is not None:
            yield i, ids


def _named(compiled, q, resting: tuple[int, ...]) -> list[int] | None:
    """The colliding pairs at ``q``, where something collides (see :func:`colliding_pair_ids`)."""
    ids = compiled.colliding_pair_ids(q, 0.0)
    if resting:
        calm = set(resting) & set(ids)
        if calm:
            res = pair_distances(compiled, q, sorted(calm))
            calm = {int(k) for k, d in zip(res.pair_ids, res.distance) if d >= -RESTING_TOLERANCE}
        ids = [k for k in ids if k not in calm]
        if not ids:
            return None
    return ids


def colliding_pair(compiled, q, resting: tuple[int, ...] = ()) -> str | None:
    """Names of the first colliding pair at ``q`` (see :func:`colliding_pair_ids`), or None."""
    ids = colliding_pair_ids(compiled, q, resting)
    return None if ids is None else _pair_text(compiled, ids)


def _pair_text(compiled, ids: list[int]) -> str:
    return " vs ".join(compiled.pair_names[ids[0]]) if ids else "unknown pair"


def dense_samples(compiled, waypoints: np.ndarray, resolution: float):
    """Yield ``(t, q)`` with fractional waypoint index ``t``, waypoints included."""
    model, data = compiled.model, compiled.data
    prev = _frame_positions(model, data, waypoints[0])
    yield 0.0, waypoints[0]
    for i in range(1, len(waypoints)):
        cur = _frame_positions(model, data, waypoints[i])
        # 1.5x: chord vs arc for rotating frames between the two ends
        steps = max(1, int(np.ceil(1.5 * np.max(np.linalg.norm(cur - prev, axis=1)) / resolution)))
        for s in range(1, steps + 1):
            a = s / steps
            yield i - 1 + a, (1 - a) * waypoints[i - 1] + a * waypoints[i]
        prev = cur


def dense_sample_array(compiled, waypoints: np.ndarray, resolution: float) -> tuple[tuple[float, ...], np.ndarray]:
    """:func:`dense_samples` at once: their fractional indices and configurations (k, nq),
    for the checks that test every sample in one call (:func:`colliding_samples`)."""
    ts, Q = zip(*dense_samples(compiled, waypoints, resolution))
    return ts, np.array(Q)


#: verdicts already given, per problem, by the trajectory's content: a backend that checks
#: its own result (trajopt, rrtc) and the orchestrator's check after it ask about the same
#: trajectory, and its dense collision check is the validator's cost (about 20 ms a door
#: trajectory); the verdict is a function of the problem and the waypoints, so it is given
#: once. A problem is never changed after it is built, and its verdicts go with it.
_VERDICTS: "weakref.WeakKeyDictionary[MotionProblem, dict[bytes, Validation]]" = weakref.WeakKeyDictionary()


def validate(problem: MotionProblem, traj: Trajectory | None) -> Validation:
    """The verdict on ``traj`` for ``problem`` (the module docstring says what is checked)."""
    try:
        W = np.ascontiguousarray(traj.waypoints, dtype=float)
    except (AttributeError, TypeError, ValueError):  # no trajectory, or not numbers: judged as it is
        return _judge(problem, traj)
    key = hashlib.blake2b(repr((tuple(traj.joint_names), W.dtype.str, W.shape)).encode() + W.tobytes(),
                          digest_size=16).digest()
    known = _VERDICTS.setdefault(problem, {})
    if key not in known:
        known[key] = _judge(problem, traj)
    verdict = known[key]
    return replace(verdict, checks=dict(verdict.checks))


def _judge(problem: MotionProblem, traj: Trajectory | None) -> Validation:
    akr = problem.akr
    compiled = akr.compiled
    if traj is None or len(traj.waypoints) == 0:
        return _fail(Failure.INVALID, "no trajectory")
    W = np.asarray(traj.waypoints, dtype=float)
    if list(traj.joint_names) != list(compiled.joint_names) or W.ndim != 2 or W.shape[1] != len(compiled.joint_names):
        return _fail(Failure.INVALID, "trajectory joints do not match the AKR")
    if not np.all(np.isfinite(W)):
        return _fail(Failure.INVALID, "trajectory has non-finite values")
    checks: dict = {"waypoints": len(W)}
    if np.max(np.abs(W[0] - problem.q_start)) > START_TOL:
        return _fail(Failure.START, "trajectory does not start at the start configuration", checks)
    lo, hi = compiled.lower, compiled.upper
    over = np.maximum(W - hi, lo - W).max(axis=0)
    if np.max(over) > LIMIT_TOL:
        j = int(np.argmax(over))
        return _fail(Failure.LIMITS, f"joint limit: {compiled.joint_names[j]} exceeded by {over[j]:.3g}", checks)

    resolution = sampling_resolution(problem.safety_distance)
    ts, Q = dense_sample_array(compiled, W, resolution)
    hit = next(colliding_samples(compiled, Q, problem.resting_pairs), None)
    end = len(Q) if hit is None else hit[0] + 1  # the samples up to the first collision, in order
    worst_chain = 0.0
    for i in range(end if akr.chain_dim > 0 else 0):
        err = float(np.max(np.abs(akr.chain_residual(Q[i]))))
        tol = CHAIN_TOL if float(ts[i]).is_integer() else CHAIN_TOL_DENSE
        worst_chain = max(worst_chain, err)
        if err > tol:
            checks.update(samples=i + 1, chain_error=err)
            return _fail(Failure.CHAIN, f"chain constraint: error {err:.3g} at waypoint {ts[i]:.2f} (tol {tol:g})", checks)
    if hit is not None:
        i, ids = hit
        checks.update(samples=i + 1)
        return _fail(Failure.COLLISION, f"collision: {_pair_text(compiled, ids)} at waypoint {ts[i]:.2f}", checks)
    checks.update(samples=len(Q), chain_error=worst_chain, resolution=resolution)
    err, ang = goal_error(akr, W[-1], problem.goal)
    checks.update(goal_error=err, goal_angle_error=ang)
    if not goal_reached(akr, W[-1], problem.goal):
        return _fail(Failure.GOAL, f"goal: error {err:.3g} (tol {problem.goal.tolerance:g}), angle {ang:.3g}", checks)
    return Validation(True, None, "", checks)
