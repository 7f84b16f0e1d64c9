"""Trajectory optimisation of a subset of the AKR's DoFs, the others held as given.

The baselines plan the base and the arm separately: the base path (A* + smoothing, the arm
fixed) and the arm's reach to the handle (the base fixed) are each this problem:

    minimise    Σ_t ‖W_v δx_t‖² + Σ_t ‖W_a δ²x_t‖²         over x_t = q_t[dofs]
    subject to  joint limits, x_1 and x_T pinned,
                d_safe − sd_p(q) ≤ 0  for the K closest *selected* pairs p at every
                interior waypoint and at points inside every segment (l1 penalty)

solved with the core SQP (:mod:`smmp.optim.sqp`) and the shared rows of
:mod:`smmp.optim.rows`. ``pairs`` selects which collision
pairs count (e.g. the base's links against the static scene): the baselines do not see
the whole A-Space, only their own part of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smmp.optim.rows import CollisionSlots, collision_between_group, collision_group, dense_hits
from smmp.optim.sqp import (
    SQPProblem,
    SQPSettings,
    pin_waypoint,
    smoothness_cost,
    solve_sqp,
    velocity_limit_rows,
    waypoint_bounds,
)
from smmp.validate import sampling_resolution


@dataclass
class SmoothResult:
    waypoints: np.ndarray  # (T, nq) full configurations
    feasible: bool  # every selected pair clear by d_safe at the samples (within the SQP tolerance)
    status: str
    iterations: int
    max_violation: float


def smooth_dofs(akr, W0: np.ndarray, dofs, pairs: np.ndarray, *, d_safe: float = 0.03, margin: float = 0.1,
                slots: int = 6, velocity_weight: float = 1.0, acceleration_weight: float = 2.0,
                max_step: float = 0.5, max_iterations: int = 50, time_limit: float = 10.0,
                segment_samples: int = 3, refine_passes: int = 3, resting: tuple[int, ...] = ()) -> SmoothResult:
    """Optimise ``W0[:, dofs]`` (first and last waypoints pinned); other DoFs stay as in ``W0``.

    ``pairs`` is a boolean mask over ``akr.compiled.pair_names``: only those pairs get
    collision rows, at the interior waypoints and at ``segment_samples`` evenly spaced
    points inside every segment. After a solve the result is checked densely (as the
    validator samples it) on the selected pairs; where it still collides, a sample is
    added and the problem re-solved from there, ``refine_passes`` times at most.
    ``resting`` pairs (a placed object on its support) keep no safety distance and may
    touch as the validator allows.
    """
    import time

    t_end = time.perf_counter() + time_limit
    fr = np.arange(1, segment_samples + 1) / (segment_samples + 1)
    seg = [(t, float(a)) for t in range(len(W0) - 1) for a in fr]
    W = np.asarray(W0, float)
    r = None
    for p in range(refine_passes + 1):
        r = _solve(akr, W, dofs, pairs, seg, d_safe, margin, slots, velocity_weight, acceleration_weight,
                   max_step, max_iterations, max(1e-3, t_end - time.perf_counter()), resting)
        if not r.feasible:
            return r
        hits = dense_hits(akr.compiled, r.waypoints, sampling_resolution(d_safe), pairs=pairs, edge=0.02,
                          resting=resting)
        if not hits:
            return r
        if p == refine_passes or time.perf_counter() >= t_end:
            break
        seg = sorted(set(seg) | set(hits))
        W = r.waypoints
    return SmoothResult(r.waypoints, True, f"still collides between samples after {refine_passes} refinements",
                        r.iterations, r.max_violation)


def _solve(akr, W0, dofs, pairs, seg, d_safe, margin, slots, velocity_weight, acceleration_weight, max_step,
           max_iterations, time_limit, resting=()) -> SmoothResult:
    c = akr.compiled
    W0 = np.asarray(W0, float)
    T, nq = W0.shape
    dofs = np.asarray(dofs, int)
    m = len(dofs)
    pairs = np.asarray(pairs, bool)
    if T < 3 or not np.any(pairs):
        return SmoothResult(W0.copy(), True, "nothing to optimise", 0, 0.0)

    def full(x: np.ndarray) -> np.ndarray:
        W = W0.copy()
        W[:, dofs] = x.reshape(T, m)
        return W

    rows = CollisionSlots(c, d_safe, margin, slots, dofs=dofs, pairs=pairs, resting=resting)
    groups = [collision_group(rows, T, full, range(1, T - 1)),
              collision_between_group(rows, full, [t for t, _ in seg], [a for _, a in seg])]
    lb, ub = waypoint_bounds(T, c.lower[dofs], c.upper[dofs])
    x0 = np.clip(W0[:, dofs], c.lower[dofs], c.upper[dofs])
    lb, ub = pin_waypoint(lb, ub, m, 0, W0[0, dofs])
    lb, ub = pin_waypoint(lb, ub, m, T - 1, W0[-1, dofs])
    P = smoothness_cost(T, m, velocity_weight, acceleration_weight)
    init_step = np.max(np.abs(np.diff(x0, axis=0)), axis=0)  # the pinned ends must stay reachable
    limit = np.maximum(max_step, 1.5 * init_step)
    problem = SQPProblem(P=P, lb=lb, ub=ub, linear=velocity_limit_rows(T, m, limit), groups=groups)
    settings = SQPSettings(max_iterations=max_iterations, time_limit_s=max(1e-3, time_limit), record_history=False)
    try:
        r = solve_sqp(problem, x0.reshape(-1), settings)
    except ValueError as exc:
        return SmoothResult(W0.copy(), False, f"optimiser error: {exc}", 0, np.inf)
    return SmoothResult(full(r.x), r.feasible, r.status, r.iterations, r.max_violation)
