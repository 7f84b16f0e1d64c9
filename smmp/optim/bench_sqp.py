"""Benchmark of the SQP core on a synthetic mobile-manipulator-like problem.

    python -m smmp.optim.bench_sqp [--T 30] [--repeats 5] [--min-trust 1e-3]

T waypoints × 12 DoF (x, y, yaw, nine "arm" joints). A planar 3-link arm hangs off the
base (yaw + the first three arm joints); its base point and three link ends are the
K = 4 collision slots per waypoint, each against the nearest of a few disc obstacles
(signed distance ≥ safety margin). An equality group puts the arm tip on a target at the
last waypoint. The start waypoint is pinned, the initial guess is the straight line
through the obstacles. Prints the time split: user callbacks, OSQP, and the solver's own
overhead per iteration.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from smmp.optim import sqp

N_DOF = 12
LINK = 0.35
OBSTACLES = np.array([[1.9, 0.1, 0.5], [3.0, -0.2, 0.45], [2.2, 1.3, 0.4]])  # x, y, r
SAFE = 0.05


def _chain_points(q: np.ndarray):
    """Points (T, 4, 2) and their Jacobians (T, 4, 2, 12) of the planar chain."""
    T = q.shape[0]
    pts = np.zeros((T, 4, 2))
    jac = np.zeros((T, 4, 2, N_DOF))
    pts[:, 0] = q[:, :2]
    jac[:, :, 0, 0] = 1.0
    jac[:, :, 1, 1] = 1.0
    angle = q[:, 2].copy()
    for k in range(1, 4):
        angle = angle + q[:, 2 + k]
        d = LINK * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        pts[:, k] = pts[:, k - 1] + d
        jac[:, k] = jac[:, k - 1]
        # this link's direction depends on yaw and arm joints 1..k (columns 2..2+k)
        for col in range(2, 3 + k):
            jac[:, k, 0, col] += -d[:, 1]
            jac[:, k, 1, col] += d[:, 0]
    return pts, jac


def build_problem(T: int = 30):
    n = N_DOF
    P = sqp.smoothness_cost(T, n, vel_weights=np.sqrt(5.0), acc_weights=np.sqrt(5.0))
    qmin = np.r_[-10, -10, -np.pi, np.full(9, -np.pi)]
    qmax = -qmin
    lb, ub = sqp.waypoint_bounds(T, qmin, qmax)
    start = np.zeros(n)
    start[3:6] = [0.3, -0.2, 0.1]
    lb, ub = sqp.pin_waypoint(lb, ub, n, 0, start)
    linear = sqp.stack_linear(sqp.velocity_limit_rows(T, n, 0.5), sqp.acceleration_limit_rows(T, n, 0.3))

    def collision(x):
        q = x.reshape(T, n)
        pts, jac = _chain_points(q)
        diff = pts[:, :, None, :] - OBSTACLES[None, None, :, :2]  # T,4,O,2
        dist = np.linalg.norm(diff, axis=3)
        sd = dist - OBSTACLES[None, None, :, 2]
        j = np.argmin(sd, axis=2)  # nearest obstacle per slot
        sd_min = np.take_along_axis(sd, j[..., None], 2)[..., 0]
        dmin = np.take_along_axis(dist, j[..., None], 2)[..., 0]
        nrm = np.take_along_axis(diff, j[..., None, None], 2)[:, :, 0, :] / dmin[..., None]
        values = SAFE - sd_min
        grad = -np.einsum("tkd,tkdj->tkj", nrm, jac)
        far = sd_min > 0.5  # unused slots: zero row, harmless value
        grad[far] = 0.0
        values[far] = -0.5
        return values.ravel(), grad

    target = np.array([4.0, 0.3])

    def goal(x):
        q = x.reshape(T, n)[-1:]
        pts, jac = _chain_points(q)
        return pts[0, 3] - target, jac[0, 3]

    groups = [
        sqp.ConstraintGroup("collision", "ineq", sqp.SparsityPattern.waypoint_rows(T, n, 4), collision),
        sqp.ConstraintGroup("goal", "eq", sqp.SparsityPattern.waypoint_rows(T, n, 2, waypoints=[T - 1]), goal),
    ]
    x0 = np.linspace(start, np.r_[3.0, 0.3, 0.0, start[3:6], np.zeros(6)], T).ravel()
    return sqp.SQPProblem(P=P, lb=lb, ub=ub, linear=linear, groups=groups), x0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--T", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--min-trust", type=float, default=sqp.SQPSettings.trust_region_min)
    args = ap.parse_args(argv)
    problem, x0 = build_problem(args.T)
    settings = sqp.SQPSettings(trust_region_min=args.min_trust)
    print(f"N = {problem.n_vars} variables, linear rows = {problem.linear.rows}")
    rows = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        r = sqp.solve_sqp(problem, x0, settings)
        wall = time.perf_counter() - t0
        other = wall - r.callback_time_s - r.qp_time_s
        rows.append((wall, r.callback_time_s, r.qp_time_s, other, r.iterations, r.qp_solves))
        print(
            f"{r.status:16s} iters {r.iterations:3d}  QPs {r.qp_solves:3d}  wall {wall * 1e3:7.1f} ms  "
            f"callbacks {r.callback_time_s * 1e3:6.1f} ms  OSQP {r.qp_time_s * 1e3:7.1f} ms "
            f"({r.qp_time_s / r.qp_solves * 1e3:.2f} ms/QP)  solver overhead "
            f"{other / r.iterations * 1e3:.2f} ms/iter  max viol {r.max_violation:.2e}  cost {r.cost:.3f}"
        )
    med = np.median(np.array(rows), axis=0)
    print(f"median: wall {med[0] * 1e3:.1f} ms, OSQP {med[2] / med[5] * 1e3:.2f} ms/QP, "
          f"overhead {med[3] / med[4] * 1e3:.2f} ms/iter")


if __name__ == "__main__":
    main()
