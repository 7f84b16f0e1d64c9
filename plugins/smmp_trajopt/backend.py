"""The ``trajopt`` motion backend: the paper's trajectory optimisation in the A-Space.

Variables are the waypoints ``q_1..q_T`` of the AKR (waypoint-major, ``x[t*n + j]``).
The problem handed to :func:`smmp.optim.sqp.solve_sqp` is

* objective: ``Σ_t ‖W_v δq_t‖² + Σ_t ‖W_a δ²q_t‖²`` with diagonal weights per DoF kind
  (base x/y, base yaw, arm, object), paper eq. "opt_objective";
* hard bounds: joint limits at every waypoint; ``q_1`` pinned to ``q_start``; a joint goal
  (``JointGoal``: the door hinge at 1.5 rad) becomes bounds on ``q_T`` of ±``goal_fraction``
  of its tolerance, so the final waypoint is inside the tolerance by construction;
* hard linear rows: per-step velocity and acceleration limits (paper eqs. cnt_vel, cnt_acc);
* ``chain`` (equality, l1): ``h_chain(q_t) = 0`` at t = 2..T (skipped when ``chain_dim == 0``);
* ``goal`` (equality, l1, pose goals only): ``task_residual(q_T) = 0`` — the same residual
  the validator's ``goal_reached`` measures, driven to zero, not just into the tolerance;
* ``collision`` (inequality, l1 hinge): ``d_safe − sd ≤ 0`` for the ``K`` most critical
  pairs (obstacle and self) within ``d_safe + collision_margin`` at every free waypoint;
  unused slots are zero rows with value −1;
* ``collision_between`` (same, between waypoints): the same K slots at points
  ``(1 − a) q_t + a q_{t+1}`` of segments, whose Jacobian splits as ``(1 − a) ∂sd`` /
  ``a ∂sd`` over the two waypoints — a discrete stand-in for TrajOpt's swept-volume
  ("continuous") term. ``segment_samples`` puts that many in every segment up front
  (default 0: on door_corridor, one midpoint per segment doubled the collision queries
  and the SQP iterations, 0.3–0.5 s → 1–2.6 s per door opening, without a success gained);
  the dense post-check below adds them only where they are needed.

QPs are solved by PIQP by default (``qp_solver``; OSQP's ADMM needed ~1000 iterations on
these LP-like l1 QPs, see ``sqp._PIQPQP``); ``qpsolvers:NAME`` runs the same SQP through any
solver qpsolvers offers (``sqp._QpsolversQP``). The initial trajectory of an action with a
chain constraint is first projected onto the chain manifold (``project_initial``).

After each SQP solve the waypoints are polished onto the chain manifold (and the final one
onto the goal) with a few min-norm Gauss–Newton steps, then the trajectory is checked
densely with the core validator. A collision the validator finds between waypoints adds a
collision sample at that spot and the problem is re-solved from the current solution
(``refine_passes`` times at most). Failing that, the next of ``retries`` attempts starts
from the initial trajectory plus a smooth random bump (seeded by ``query.seed``).
Every attempt and pass shares ``query.time_budget``. The backend never raises for an
unsolvable problem; the result says why it failed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from smmp.goals import goal_reached, joint_indices, task_residual
from smmp.kinematics.collision import distance_rows
from smmp.motion import (Deadline, Failure, InitialGuess, JointGoal, MotionProblem, MotionQuery, MotionResult,
                         Trajectory, failed)
from smmp.optim.rows import CollisionSlots, chain_group, collision_between_group, collision_group, dense_hits
from smmp.optim.sqp import (
    ConstraintGroup,
    SparsityPattern,
    SQPProblem,
    SQPSettings,
    acceleration_limit_rows,
    pin_waypoint,
    qp_solver_problem,
    smoothness_cost,
    solve_sqp,
    stack_linear,
    velocity_limit_rows,
    waypoint_bounds,
)
from smmp.validate import sampling_resolution, validate


@dataclass
class TrajOptSettings:
    """Everything the backend can be told (the component parameters, see plugin.py)."""

    waypoints: int = 30
    # per DoF kind: base x/y, base yaw (and other base rotations), arm, object joints
    velocity_weights: tuple[float, ...] = (1.0, 0.5, 1.0, 0.5)
    acceleration_weights: tuple[float, ...] = (2.0, 1.0, 2.0, 1.0)
    max_step: tuple[float, ...] = (0.5, 0.5, 0.5, 0.5)  # per waypoint step (m or rad)
    max_acceleration: tuple[float, ...] = (0.3, 0.3, 0.3, 0.3)  # per step^2
    safety_distance: float = 0.0  # <= 0: the problem's
    collision_margin: float = 0.08  # pairs closer than safety + margin get rows
    collision_slots: int = 4  # K rows per waypoint / segment sample
    segment_samples: int = 0  # collision samples inside every segment (more are added where the dense check collides)
    collision_weight: float = 1.0
    chain_weight: float = 1.0
    goal_weight: float = 1.0
    goal_fraction: float = 0.5  # joint goals: bounds at this fraction of the tolerance
    max_iterations: int = 100
    time_limit: float = 80.0  # per SQP solve (the problem's budget caps it)
    retries: int = 5  # attempts in all (authors: 5 per action)
    retry_perturbation: float = 0.3  # amplitude (m / rad) of the smooth bump of a retry
    structured_retries: bool = False  # attempts 2 and 3: yaw and arm turn late / early (no gain measured on door)
    project_initial: bool = True  # put the initial trajectory on the chain manifold first
    refine_passes: int = 3  # re-solves after adding samples where the dense check collides
    constraint_tolerance: float = 5e-3  # docs/reference-setup.md; the polish step then tightens the chain
    min_improve_frac: float = 1e-3  # stop when the predicted merit gain is below this fraction
    trust_region: float = 0.1
    penalty_initial: float = 10.0
    qp_solver: str = "piqp"  # "piqp" (interior point, robust on these LP-like QPs), "osqp" or "qpsolvers:NAME"
    qp_eps: float = 1e-3
    qp_max_iter: int = 4000
    osqp_settings: dict = field(default_factory=dict)  # passed through to OSQP (not a component parameter)

    def __post_init__(self):
        if self.waypoints < 3:
            raise ValueError("trajopt: waypoints must be >= 3")
        why = qp_solver_problem(self.qp_solver)
        if why:
            raise ValueError(f"trajopt: qp_solver {why}")


def _per_kind(akr, values, what: str) -> np.ndarray:
    """Expand (base_xy, base_rot, arm, object) values to one per AKR DoF."""
    vals = list(values)
    if len(vals) == 1:
        vals = vals * 4
    if len(vals) != 4:
        raise ValueError(f"trajopt: {what}: expected 4 values (base xy, base rotation, arm, object), got {len(vals)}")
    out = np.full(akr.nq, vals[3], dtype=float)
    base = list(akr.base_dofs)
    names = akr.compiled.joint_names
    for i in base:
        prismatic = akr.tree.joints[names[i]].type == "prismatic"
        out[i] = vals[0] if prismatic else vals[1]
    out[list(akr.arm_dofs)] = vals[2]
    return out


@lru_cache(maxsize=64)
def _fixed_parts(T: int, vel_w: tuple, acc_w: tuple, vmax: tuple, amax: tuple):
    """The smoothness cost and the velocity/acceleration rows: the same for every problem of
    one waypoint count and DoF weights (retries, refine passes, every action of a kind),
    so built once (about 10 ms each time otherwise). Shared: never modified."""
    n = len(vel_w)
    P = smoothness_cost(T, n, np.array(vel_w), np.array(acc_w))
    linear = stack_linear(velocity_limit_rows(T, n, np.array(vmax)), acceleration_limit_rows(T, n, np.array(amax)))
    return P, linear


@dataclass
class _Samples:
    """Collision sample points: waypoints (t, 0) and points inside segments (t, a)."""

    waypoints: np.ndarray  # (k,) waypoint indices
    seg_t: np.ndarray  # (m,) segment start indices
    seg_a: np.ndarray  # (m,) fractions in (0, 1)


class TrajOptProblem:
    """The SQP problem of one motion problem, with its constraint callbacks.

    Kept as an object so that tests can evaluate every group and compare Jacobians with
    finite differences, exactly as the solver sees them.
    """

    def __init__(self, problem: MotionProblem, s: TrajOptSettings, samples: _Samples | None = None):
        self.problem = problem
        self.s = s
        akr = problem.akr
        self.akr = akr
        self.c = akr.compiled
        T, n = s.waypoints, akr.nq
        self.T, self.n = T, n
        self.d_safe = s.safety_distance if s.safety_distance > 0 else problem.safety_distance
        self.K = s.collision_slots
        if samples is None:
            fr = (np.arange(1, s.segment_samples + 1) / (s.segment_samples + 1)) if s.segment_samples > 0 else np.zeros(0)
            seg_t = np.repeat(np.arange(T - 1), len(fr))
            seg_a = np.tile(fr, T - 1)
            samples = _Samples(np.arange(1, T), seg_t, seg_a)
        self.samples = samples

        P, linear = _fixed_parts(T, tuple(_per_kind(akr, s.velocity_weights, "velocity_weights")),
                                 tuple(_per_kind(akr, s.acceleration_weights, "acceleration_weights")),
                                 tuple(_per_kind(akr, s.max_step, "max_step")),
                                 tuple(_per_kind(akr, s.max_acceleration, "max_acceleration")))
        lb, ub = waypoint_bounds(T, self.c.lower, self.c.upper)
        q0 = np.clip(np.asarray(problem.q_start, dtype=float), self.c.lower, self.c.upper)
        lb, ub = pin_waypoint(lb, ub, n, 0, q0)
        lb[0:n] = ub[0:n] = np.asarray(problem.q_start, dtype=float)  # exact, even if outside limits
        goal = problem.goal
        groups: list[ConstraintGroup] = []
        if isinstance(goal, JointGoal):
            idx = joint_indices(akr, goal.joints)
            tol = s.goal_fraction * goal.tolerance
            v = np.asarray(goal.values, dtype=float)
            k = (T - 1) * n + idx
            lb[k] = np.maximum(lb[k], v - tol)
            ub[k] = np.minimum(ub[k], v + tol)
            if np.any(lb[k] > ub[k]):  # goal outside the joint limits: keep it infeasible but well-posed
                lb[k] = ub[k] = np.clip(v, self.c.lower[idx], self.c.upper[idx])
        else:
            r, _ = task_residual(akr, q0, goal)
            self.goal_rows = len(r)
            groups.append(ConstraintGroup(
                "goal", "eq", SparsityPattern.waypoint_rows(T, n, len(r), waypoints=[T - 1]),
                self._goal, weight=s.goal_weight))
        full = self._wp
        if akr.chain_dim > 0:
            groups.append(chain_group(akr, T, full, range(1, T), weight=s.chain_weight))
        if self.K > 0 and len(self.c.pair_names):
            self.slots = CollisionSlots(self.c, self.d_safe, s.collision_margin, self.K,
                                        resting=problem.resting_pairs)
            groups.append(collision_group(self.slots, T, full, samples.waypoints, weight=s.collision_weight))
            if len(samples.seg_t):
                groups.append(collision_between_group(self.slots, full, samples.seg_t, samples.seg_a,
                                                      weight=s.collision_weight))
        self.lb, self.ub = lb, ub
        self.sqp = SQPProblem(P=P, lb=lb, ub=ub, linear=linear, groups=groups)

    # -- callbacks ---------------------------------------------------------------------
    def _wp(self, x):
        return x.reshape(self.T, self.n)

    def _goal(self, x):
        r, J = task_residual(self.akr, self._wp(x)[-1], self.problem.goal)
        return r, J

    def with_samples(self, seg_t, seg_a) -> "TrajOptProblem":
        """The same problem with extra collision samples inside segments."""
        st = np.concatenate([self.samples.seg_t, np.asarray(seg_t, dtype=int)])
        sa = np.concatenate([self.samples.seg_a, np.asarray(seg_a, dtype=float)])
        order = np.lexsort((sa, st))
        return TrajOptProblem(self.problem, self.s, _Samples(self.samples.waypoints, st[order], sa[order]))


# --------------------------------------------------------------------------------------
# Polishing and checks
# --------------------------------------------------------------------------------------


def polish(problem: MotionProblem, W: np.ndarray, iterations: int = 3) -> np.ndarray:
    """Project waypoints 2..T onto the chain manifold (min-norm Gauss–Newton steps) and
    the last one also onto a pose goal; joint limits kept, joint goals untouched."""
    akr = problem.akr
    lo, hi = akr.compiled.lower, akr.compiled.upper
    W = W.copy()
    pose_goal = not isinstance(problem.goal, JointGoal)
    frozen = np.zeros(akr.nq, bool)
    if not pose_goal:
        frozen[joint_indices(akr, problem.goal.joints)] = True
    for t in range(1, len(W)):
        last = t == len(W) - 1
        if akr.chain_dim == 0 and not (last and pose_goal):
            continue
        q = W[t]
        for _ in range(iterations):
            rs, Js = [], []
            if akr.chain_dim > 0:
                rc, Jc = akr.chain_terms(q)
                rs.append(rc)
                Js.append(Jc)
            if last and pose_goal:
                r, J = task_residual(akr, q, problem.goal)
                rs.append(r)
                Js.append(J)
            r, J = np.concatenate(rs), np.vstack(Js)
            if np.max(np.abs(r)) < 1e-7:
                break
            if last:
                J = J * ~frozen  # keep the joint goal's value
            dq = -J.T @ np.linalg.solve(J @ J.T + 1e-9 * np.eye(len(r)), r)
            q = np.clip(q + dq, lo, hi)
        W[t] = q
    return W


def project_initial(problem: MotionProblem, W: np.ndarray, iterations: int = 10, base_weight: float = 3.0,
                    keep_last: bool = True) -> np.ndarray:
    """Put an initial trajectory on the chain manifold: each waypoint in turn, with the
    object joints held at their initial values, takes the previous waypoint's correction
    and then min-norm Gauss–Newton steps on ``h_chain`` (an IK along the object path)."""
    akr = problem.akr
    if akr.chain_dim == 0:
        return W
    lo, hi = akr.compiled.lower, akr.compiled.upper
    free = np.ones(akr.nq, bool)
    free[list(akr.object_dofs)] = False
    winv = np.ones(akr.nq)
    winv[list(akr.base_dofs)] = 1.0 / base_weight**2  # the base keeps to its (A*) path, the arm adapts
    winv = winv[free]
    out = W.copy()
    carry = np.zeros(akr.nq)
    for t in range(1, len(W)):
        q = np.clip(W[t] + carry, lo, hi)
        for _ in range(iterations):
            r = akr.chain_residual(q)
            if np.max(np.abs(r)) < 1e-6:
                break
            J = akr.chain_jacobian(q)[:, free]
            JW = J * winv
            dq = -JW.T @ np.linalg.solve(JW @ J.T + 1e-6 * np.eye(len(r)), r)
            dq *= min(1.0, 0.3 / max(1e-12, np.max(np.abs(dq))))
            q[free] = np.clip(q[free] + dq, lo[free], hi[free])
        if t < len(W) - 1 or not keep_last:
            out[t] = q
            carry = q - W[t]
    return out


def worst_pair(tp: "TrajOptProblem", W: np.ndarray) -> str:
    """`` (a vs b at waypoint t)`` for the pair deepest inside the safety distance."""
    best = (np.inf, "", 0)
    for t in range(1, len(W)):
        d, _, ids = distance_rows(tp.c, W[t], tp.d_safe)
        if len(d) and d.min() < best[0]:
            k = int(np.argmin(d))
            best = (float(d[k]), " vs ".join(tp.c.pair_names[int(ids[k])]), t)
    return f" ({best[1]} at {best[0]:.3f} m, waypoint {best[2] + 1})" if best[1] else ""


def retime(W: np.ndarray, dofs, schedule: np.ndarray) -> np.ndarray:
    """``W`` with the given DoFs moved from start to end along ``schedule`` (0 → 1)."""
    out = W.copy()
    d = list(dofs)
    out[:, d] = W[0, d][None] + schedule[:, None] * (W[-1, d] - W[0, d])[None]
    return out


def retry_start(W0: np.ndarray, attempt: int, problem: MotionProblem, rng, scale) -> np.ndarray:
    """Initial trajectory of attempt ``attempt``: the initialiser's, then the base yaw and the
    arm turning late (after the base has travelled, e.g. through a doorway), then early,
    then smooth random bumps (``smooth_bump``)."""
    T = len(W0)
    u = np.linspace(0.0, 1.0, T)
    akr = problem.akr
    turning = [*akr.base_dofs[2:], *akr.arm_dofs]
    if attempt == 0:
        return W0
    if attempt == 1:
        return retime(W0, turning, np.clip(2 * u - 1, 0, 1) ** 2 * (3 - 2 * np.clip(2 * u - 1, 0, 1)))
    if attempt == 2:
        v = np.clip(2 * u, 0, 1)
        return retime(W0, turning, v * v * (3 - 2 * v))
    return W0 + smooth_bump(rng, T, scale)


def smooth_bump(rng: np.random.Generator, T: int, scale: np.ndarray) -> np.ndarray:
    """A random perturbation that vanishes at both ends: one sine arch per DoF."""
    s = np.sin(np.pi * np.linspace(0.0, 1.0, T))[:, None]
    return s * rng.normal(0.0, 1.0, len(scale))[None, :] * scale[None, :]


# --------------------------------------------------------------------------------------
# The backend
# --------------------------------------------------------------------------------------


@dataclass
class _Attempt:
    W: np.ndarray
    failure: Failure | None  # None: success
    reason: str
    info: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.failure is None


class TrajOptBackend:
    """``MotionBackend`` by sequential convex optimisation (see the module docstring)."""

    def __init__(self, **params):
        fields = TrajOptSettings.__dataclass_fields__
        kw = {k: (tuple(v) if isinstance(v, (list, tuple)) else v) for k, v in params.items() if k in fields}
        unknown = set(params) - set(fields)
        if unknown:
            raise TypeError(f"trajopt: unknown settings {sorted(unknown)}")
        self.settings = TrajOptSettings(**kw)

    def sqp_settings(self, time_limit: float) -> SQPSettings:
        s = self.settings
        qp_solver = s.qp_solver
        if qp_solver == "piqp" and not _have_piqp():
            qp_solver = "osqp"
        return SQPSettings(
            max_iterations=s.max_iterations, time_limit_s=max(1e-3, time_limit),
            constraint_tolerance=s.constraint_tolerance, trust_region_initial=s.trust_region,
            min_approx_improve_frac=s.min_improve_frac,
            penalty_initial=s.penalty_initial, record_history=False, qp_eps_abs=s.qp_eps, qp_eps_rel=s.qp_eps,
            qp_max_iter=s.qp_max_iter, osqp_settings=dict(s.osqp_settings), qp_solver=qp_solver)

    def initial(self, problem: MotionProblem, query: MotionQuery, initialiser) -> InitialGuess:
        """The initialiser's guess (a straight line without one), starting exactly at q_start.
        A guess of the wrong shape breaks the initialiser's contract: an error, not a fallback."""
        T, n = self.settings.waypoints, problem.akr.nq
        if initialiser is None:
            s = np.linspace(0.0, 1.0, T)[:, None]
            guess = InitialGuess((1 - s) * problem.q_start[None] + s * np.asarray(query.q_goal)[None])
        else:
            guess = initialiser.initial_trajectory(problem, query, T)
        W = np.array(guess.waypoints, dtype=float)
        if W.shape != (T, n) or not np.all(np.isfinite(W)):
            raise ValueError(f"initialiser returned waypoints of shape {W.shape} (expected {(T, n)}, finite)")
        W[0] = problem.q_start
        return InitialGuess(W, guess.fallback)

    def solve(self, problem: MotionProblem, query: MotionQuery, initialiser) -> MotionResult:
        t_start = time.perf_counter()
        deadline = Deadline(query.time_budget)
        s = self.settings
        info: dict = {"attempts": [], "waypoints": s.waypoints}
        guess = self.initial(problem, query, initialiser)
        W0 = guess.waypoints
        if guess.fallback:
            info["initialiser_fallback"] = guess.fallback
        base = TrajOptProblem(problem, s)
        rng = np.random.default_rng([int(query.seed), 7])
        scale = np.full(problem.akr.nq, s.retry_perturbation)
        scale[list(problem.akr.object_dofs)] = 0.0
        best: _Attempt | None = None
        iterations = 0
        for attempt in range(max(1, s.retries)):
            if deadline.expired():
                break
            x0 = retry_start(W0, attempt, problem, rng, scale) if s.structured_retries else (
                W0 if attempt == 0 else W0 + smooth_bump(rng, s.waypoints, scale))
            x0 = np.clip(x0, problem.akr.compiled.lower, problem.akr.compiled.upper)
            x0[0] = problem.q_start
            if s.project_initial:
                x0 = project_initial(problem, x0)
            res = self._attempt(problem, base, x0, deadline)
            iterations += res.info.get("iterations", 0)
            info["attempts"].append({k: v for k, v in res.info.items()})
            if res.success:
                best = res
                break
            if best is None or _rank(res) < _rank(best):
                best = res
        elapsed = time.perf_counter() - t_start
        if best is None:
            return failed(Failure.TIMEOUT, f"timeout: no attempt within the time budget {query.time_budget:g} s",
                          iterations=iterations, planning_time_s=elapsed, info=info)
        traj = Trajectory(problem.joint_names, best.W)
        if best.success:
            return MotionResult(traj, True, iterations=iterations, planning_time_s=elapsed, info=info)
        if deadline.expired():
            return failed(Failure.TIMEOUT, f"timeout after {len(info['attempts'])} attempt(s): {best.reason}", traj,
                          iterations=iterations, planning_time_s=elapsed, info=info)
        return failed(best.failure, best.reason, traj, iterations=iterations, planning_time_s=elapsed, info=info)

    def _attempt(self, problem: MotionProblem, tp: TrajOptProblem, x0: np.ndarray, deadline: Deadline) -> _Attempt:
        s = self.settings
        x = x0.reshape(-1)
        log: dict = {"iterations": 0, "qp_solves": 0, "passes": 0}
        W = x0
        failure, reason = Failure.NOT_CONVERGED, "not solved"
        for p in range(s.refine_passes + 1):
            if deadline.expired():
                failure, reason = Failure.TIMEOUT, f"timeout ({reason})"
                break
            try:
                r = solve_sqp(tp.sqp, x, self.sqp_settings(min(s.time_limit, deadline.remaining())))
            except ValueError as exc:  # malformed numbers (NaN from a degenerate model): a failure
                return _Attempt(W, Failure.NOT_CONVERGED, f"optimiser error: {exc}", log)
            log["iterations"] += r.iterations
            log["qp_solves"] += r.qp_solves
            log["passes"] = p + 1
            log["status"] = r.status
            log["violations"] = {k: round(v, 6) for k, v in r.violations.items()}
            for k, v in (("sqp_time_s", r.time_s), ("callback_time_s", r.callback_time_s), ("qp_time_s", r.qp_time_s)):
                log[k] = round(log.get(k, 0.0) + v, 4)
            x = r.x
            W = polish(problem, x.reshape(tp.T, tp.n))
            if not r.feasible:
                worst = max(r.violations, key=r.violations.get) if r.violations else "?"
                reason = f"did not converge ({r.status}): {worst} violation {r.max_violation:.3g}"
                if worst.startswith("collision"):  # a group name of TrajOptProblem, not a message
                    reason += " m" + worst_pair(tp, x.reshape(tp.T, tp.n))
                return _Attempt(W, Failure.NOT_CONVERGED, reason, log)
            check = validate(problem, Trajectory(problem.joint_names, W))
            if check.success:
                return _Attempt(W, None, "", log)
            failure, reason = check.failure, check.reason
            if failure is not Failure.COLLISION:
                return _Attempt(W, failure, reason, log)
            hits = dense_hits(problem.akr.compiled, W, sampling_resolution(problem.safety_distance),
                              resting=problem.resting_pairs)
            if not hits or p == s.refine_passes:
                break
            tp = tp.with_samples([h[0] for h in hits], [h[1] for h in hits])
            x = W.reshape(-1)
            log["added_samples"] = log.get("added_samples", 0) + len(hits)
        return _Attempt(W, failure, reason, log)


def _have_piqp() -> bool:
    import importlib.util

    return importlib.util.find_spec("piqp") is not None


def _rank(a: _Attempt) -> tuple:
    """Order of failed attempts for the report: those that passed the optimiser and failed
    a later (validator) check first."""
    return (a.failure in (Failure.NOT_CONVERGED, Failure.TIMEOUT), a.info.get("iterations", 0))
