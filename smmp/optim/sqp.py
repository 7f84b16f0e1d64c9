"""Sequential convex optimisation in the style of TrajOpt (Schulman et al., 2014).

Robot-independent. The problem is

    minimise    ½ xᵀ P x + cᵀ x  +  μ Σ_groups w_g Σ_rows penalty(row)
    subject to  lb ≤ x ≤ ub                      (hard: joint limits, pinned waypoints)
                l_lin ≤ A_lin x ≤ u_lin          (hard: velocity/acceleration limits, ...)

where every nonlinear constraint group is either an equality ``h(x) = 0`` (penalty
``|h|``) or an inequality ``g(x) ≤ 0`` (penalty ``max(g, 0)``), given as a callback that
returns values and a Jacobian on a sparsity pattern fixed up front.

Each SQP iteration linearises the groups at the current iterate ``x_k`` and solves the
convex QP (the l1 terms become slack variables)

    min  ½ xᵀPx + cᵀx + μ Σ w (t_eq) + μ Σ w (s_in)
    s.t. max(lb, x_k − Δ) ≤ x ≤ min(ub, x_k + Δ)         trust region folded into bounds
         l_lin ≤ A_lin x ≤ u_lin
         −t ≤ h(x_k) + J_h (x − x_k) ≤ t                  (two rows, t ≥ |·| implied)
         g(x_k) + J_g (x − x_k) ≤ s,   s ≥ 0

The QP's constraint matrix has one sparsity pattern for the whole solve, so OSQP is set
up once and every later QP is ``update(q=, l=, u=, Ax=)`` + a warm-started solve; the
Jacobian values are scattered into ``A.data`` through index maps computed at setup. PIQP
(``qp_solver="piqp"``) keeps its own fixed pattern the same way; ``"qpsolvers:NAME"`` hands
each QP to any solver of qpsolvers, warm-started from the previous solution
(:func:`qp_solver_problem` says why a name cannot run).

Trust region (as TrajOpt's ``BasicTrustRegionSQP``): ratio = actual / predicted merit
improvement; below ``improve_ratio_threshold`` the step is rejected and Δ shrinks, else
it is accepted and Δ expands. The inner loop "converges" when the predicted improvement
is tiny, the step is tiny or Δ falls below its minimum; then, if constraints are still
violated beyond the tolerance, the penalty μ is raised and the inner loop restarts.

Jacobian callbacks are where the robot lives: see :class:`ConstraintGroup`.
"""

from __future__ import annotations

import enum
import time
import warnings
from dataclasses import dataclass, field
from typing import Callable, Literal, Sequence

import numpy as np
import osqp
import scipy.sparse as sp

__all__ = [
    "SparsityPattern",
    "ConstraintGroup",
    "LinearConstraints",
    "SQPProblem",
    "SQPSettings",
    "SQPResult",
    "QPRecord",
    "solve_sqp",
    "qp_solver_problem",
    "difference_matrix",
    "smoothness_cost",
    "quadratic_cost",
    "velocity_limit_rows",
    "acceleration_limit_rows",
    "fixed_waypoint_rows",
    "stack_linear",
    "waypoint_bounds",
    "pin_waypoint",
]

_OSQP_INF = 1e30


# --------------------------------------------------------------------------------------
# Problem description
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SparsityPattern:
    """Fixed sparsity of a constraint group's Jacobian, in CSR form.

    Row ``r`` touches columns ``indices[indptr[r]:indptr[r+1]]``. The Jacobian values a
    callback returns are laid out in exactly this order (``nnz`` numbers, row-major).
    Columns within a row must be distinct.
    """

    indptr: np.ndarray
    indices: np.ndarray

    def __post_init__(self):
        indptr = np.asarray(self.indptr, dtype=np.int64)
        indices = np.asarray(self.indices, dtype=np.int64)
        if indptr.ndim != 1 or indptr.size < 1 or indptr[0] != 0 or np.any(np.diff(indptr) < 0):
            raise ValueError("SparsityPattern: indptr must start at 0 and be non-decreasing")
        if indptr[-1] != indices.size:
            raise ValueError("SparsityPattern: indptr[-1] must equal len(indices)")
        object.__setattr__(self, "indptr", indptr)
        object.__setattr__(self, "indices", indices)

    @property
    def rows(self) -> int:
        return int(self.indptr.size - 1)

    @property
    def nnz(self) -> int:
        return int(self.indices.size)

    def row_of_entry(self) -> np.ndarray:
        """Row index of every stored entry (length ``nnz``)."""
        return np.repeat(np.arange(self.rows), np.diff(self.indptr))

    @classmethod
    def from_rows(cls, columns: Sequence[Sequence[int]]) -> "SparsityPattern":
        """One list of column indices per row."""
        lengths = [len(c) for c in columns]
        indptr = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        indices = (
            np.concatenate([np.asarray(c, dtype=np.int64) for c in columns])
            if columns and indptr[-1] > 0
            else np.zeros(0, np.int64)
        )
        return cls(indptr, indices)

    @classmethod
    def dense(cls, rows: int, n_vars: int) -> "SparsityPattern":
        """Every row touches every variable (small problems, tests)."""
        return cls(
            np.arange(rows + 1, dtype=np.int64) * n_vars,
            np.tile(np.arange(n_vars, dtype=np.int64), rows),
        )

    @classmethod
    def waypoint_rows(
        cls,
        T: int,
        n: int,
        rows_per_waypoint: int,
        waypoints: Sequence[int] | None = None,
        dofs: Sequence[int] | None = None,
    ) -> "SparsityPattern":
        """``rows_per_waypoint`` rows for each waypoint, each touching that waypoint's DoFs.

        Variables are waypoint-major (``x[t*n + j]``). Rows are ordered by waypoint, then
        slot; within a row the columns follow ``dofs`` (default: all ``n``). The Jacobian
        a callback returns can then be an array of shape ``(len(waypoints), K, len(dofs))``
        or ``(rows, len(dofs))`` — anything that ravels to ``nnz`` in that order.
        Example: a collision group with K slots per waypoint.
        """
        wps = np.arange(T) if waypoints is None else np.asarray(waypoints, dtype=np.int64)
        cols = np.arange(n) if dofs is None else np.asarray(dofs, dtype=np.int64)
        if np.any(wps < 0) or np.any(wps >= T) or np.any(cols < 0) or np.any(cols >= n):
            raise ValueError("SparsityPattern.waypoint_rows: waypoint or dof out of range")
        k = len(cols)
        rows = len(wps) * rows_per_waypoint
        per_row = (np.repeat(wps, rows_per_waypoint)[:, None] * n + cols[None, :]).ravel()
        return cls(np.arange(rows + 1, dtype=np.int64) * k, per_row.astype(np.int64))


@dataclass
class ConstraintGroup:
    """A group of nonlinear constraint rows with a fixed sparsity pattern.

    ``kind="eq"``: ``h(x) = 0``, penalised with ``|h|``. ``kind="ineq"``: ``g(x) ≤ 0``,
    penalised with ``max(g, 0)``.

    ``evaluate(x) -> (values, jac)``: ``values`` has ``pattern.rows`` entries; ``jac`` is
    either the ``nnz`` Jacobian entries in pattern order (any shape that ravels to that),
    or the full dense Jacobian of shape ``(rows, len(x))`` (it is then gathered on the
    pattern; convenient for small problems). Unused slots (for example collision pairs
    that are far away) should return a zero Jacobian row and a harmless value (≤ 0 for an
    inequality). ``values(x) -> values`` is optional: if given, it is used at trial points
    (which may be rejected) and ``evaluate`` only at accepted points.

    Groups are evaluated one after the other at the same ``x``; callbacks that share
    work (forward kinematics for all waypoints) can cache it keyed on ``x``.

    ``weight`` multiplies the global penalty coefficient for this group's rows.
    """

    name: str
    kind: Literal["eq", "ineq"]
    pattern: SparsityPattern
    evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    values: Callable[[np.ndarray], np.ndarray] | None = None
    weight: float = 1.0

    def __post_init__(self):
        if self.kind not in ("eq", "ineq"):
            raise ValueError(f"ConstraintGroup {self.name!r}: kind must be 'eq' or 'ineq', got {self.kind!r}")
        if not self.weight > 0:
            raise ValueError(f"ConstraintGroup {self.name!r}: weight must be > 0")


@dataclass
class LinearConstraints:
    """Hard linear rows ``l ≤ A x ≤ u`` (``±inf`` allowed)."""

    A: sp.spmatrix
    l: np.ndarray
    u: np.ndarray

    def __post_init__(self):
        self.A = sp.csr_matrix(self.A)
        self.l = np.asarray(self.l, dtype=float).reshape(-1)
        self.u = np.asarray(self.u, dtype=float).reshape(-1)
        if not (self.A.shape[0] == self.l.size == self.u.size):
            raise ValueError("LinearConstraints: A, l and u disagree in row count")
        if np.any(self.l > self.u):
            raise ValueError("LinearConstraints: some l > u")

    @property
    def rows(self) -> int:
        return int(self.A.shape[0])


@dataclass
class SQPProblem:
    """Everything :func:`solve_sqp` needs besides the initial guess and the settings.

    ``P`` (N×N, symmetric positive semidefinite, sparse) and ``c`` define the convex cost
    ``½ xᵀPx + cᵀx``; ``lb``/``ub`` are hard bounds (``±inf`` allowed, ``lb == ub`` pins a
    variable exactly); ``linear`` are hard linear rows; ``groups`` the nonlinear groups.
    """

    P: sp.spmatrix
    c: np.ndarray | None = None
    lb: np.ndarray | None = None
    ub: np.ndarray | None = None
    linear: LinearConstraints | None = None
    groups: list[ConstraintGroup] = field(default_factory=list)

    @property
    def n_vars(self) -> int:
        return int(self.P.shape[0])


@dataclass
class SQPSettings:
    """Settings of :func:`solve_sqp`. Defaults follow docs/reference-setup.md (the authors'
    TrajOpt settings) where it states them, TrajOpt's own defaults elsewhere.

    ``trust_region_min`` is 1e-3 rather than the authors' 0.01 or TrajOpt's 1e-4: the
    variables are metres and radians and the constraint tolerance is 5e-3, so with 0.01
    the inner loop can give up while a step smaller than the tolerance would still fix a
    violation (a 1 m lever turns 0.01 rad into 1 cm), and with 1e-4 every stall costs
    ~3 extra rejected QP solves (×0.5 from 1e-3) for steps far below anything that
    matters physically. Measured (variants of ``python -m smmp.optim.bench_sqp``, 31
    random obstacle layouts, a third of them infeasible): success was identical for
    1e-4, 1e-3 and 1e-2, the worst case took 108 / 51 / 31 QP solves.
    """

    max_iterations: int = 100  # convexifications (authors: 100 benchmark, 500 household)
    time_limit_s: float = 80.0  # authors: 80 s per solve
    trust_region_initial: float = 0.1
    trust_region_min: float = 1e-3
    trust_region_max: float = 10.0
    trust_expand: float = 1.5  # authors (docs/reference-setup.md)
    trust_shrink: float = 0.5  # authors (docs/reference-setup.md)
    improve_ratio_threshold: float = 0.25  # TrajOpt
    min_approx_improve: float = 1e-4  # TrajOpt: absolute predicted-merit improvement
    min_approx_improve_frac: float = 1e-5  # relative to |merit|; TrajOpt: disabled
    step_tolerance: float = 1e-5  # ‖x_{k+1} − x_k‖∞ below this ends the inner loop
    constraint_tolerance: float = 5e-3  # authors (docs/reference-setup.md)
    penalty_initial: float = 10.0  # authors: coefficient 10 (docs/reference-setup.md)
    penalty_increase: float = 10.0  # TrajOpt merit_coeff_increase_ratio
    penalty_max: float = 1e5  # 4 increases from 10 (TrajOpt allows 5)
    # OSQP accuracy. 1e-3 took half the ADMM iterations of 1e-4 on the synthetic benchmark
    # with the same success and cost within 0.02%: merit, ratio and violations are always
    # evaluated exactly at the returned x, so QP accuracy only affects step quality, and
    # bounds are enforced exactly by clipping. Hard linear rows hold to about this accuracy
    # (reported as SQPResult.linear_violation); set qp_polish for exact active rows.
    qp_eps_abs: float = 1e-3
    qp_eps_rel: float = 1e-3
    qp_max_iter: int = 4000
    qp_polish: bool = False
    osqp_settings: dict = field(default_factory=dict)  # solver-specific settings, passed as given (OSQP.setup, PIQP, qpsolvers)
    qp_solver: str = "osqp"  # or "piqp" (see _PIQPQP), or "qpsolvers:NAME" (see _QpsolversQP, qp_solver_problem)
    second_order_correction: bool = True
    record_history: bool = True

    def __post_init__(self):
        if not (0 < self.trust_shrink < 1 <= self.trust_expand):
            raise ValueError("SQPSettings: need 0 < trust_shrink < 1 <= trust_expand")
        if not (0 < self.trust_region_min <= self.trust_region_initial <= self.trust_region_max):
            raise ValueError("SQPSettings: need 0 < trust_region_min <= trust_region_initial <= trust_region_max")
        if self.penalty_increase <= 1 or self.penalty_initial <= 0:
            raise ValueError("SQPSettings: need penalty_initial > 0 and penalty_increase > 1")
        if self.max_iterations < 1:
            raise ValueError("SQPSettings: max_iterations must be >= 1")
        problem = qp_solver_problem(self.qp_solver)
        if problem:
            raise ValueError(f"SQPSettings: qp_solver {problem}")


@dataclass
class QPRecord:
    """One QP solve: penalty, trust region used, predicted/actual merit improvement."""

    iteration: int
    penalty: float
    trust_region: float
    predicted: float
    actual: float
    ratio: float
    accepted: bool
    qp_status: str
    soc: bool = False  # a second-order-correction re-solve of the previous trial
    step: float = np.nan  # ‖x_new − x_k‖∞ of the QP's step (nan: the QP gave none)


class SQPStatus(enum.StrEnum):
    """How :func:`solve_sqp` ended (a string: it is written to result files as it is)."""

    CONVERGED = "converged"
    INFEASIBLE = "infeasible"
    ITERATION_LIMIT = "iteration_limit"
    TIME_LIMIT = "time_limit"


@dataclass
class SQPResult:
    """Outcome of :func:`solve_sqp`. ``x`` is the last accepted iterate (never a rejected
    trial point). ``status`` (:class:`SQPStatus`): ``"converged"`` (constraints within
    tolerance and the inner loop converged), ``"infeasible"`` (penalty at its maximum and
    constraints still violated, or the hard linear constraints/bounds are inconsistent),
    ``"iteration_limit"``, ``"time_limit"`` (also when a QP ran out of the time left, as its
    :class:`QPOutcome` says, whatever the solver's words). ``feasible`` says whether ``x``
    satisfies every group within the tolerance regardless of status (an iteration-limited
    result can still be usable).
    """

    x: np.ndarray
    status: SQPStatus
    converged: bool
    feasible: bool
    violations: dict[str, float]
    max_violation: float
    linear_violation: float
    cost: float
    merit: float
    penalty: float
    iterations: int
    qp_solves: int
    time_s: float
    callback_time_s: float
    qp_time_s: float
    message: str = ""
    history: list[QPRecord] = field(default_factory=list)


# --------------------------------------------------------------------------------------
# Objective and linear-row helpers
# --------------------------------------------------------------------------------------


def difference_matrix(T: int, n: int, order: int) -> sp.csr_matrix:
    """Finite-difference operator on a waypoint-major trajectory ``x[t*n + j]``.

    ``order=1``: rows ``q_{t+1} − q_t`` for t = 0..T−2; ``order=2``:
    ``q_{t+1} − 2 q_t + q_{t−1}`` for t = 1..T−2. Row ``r*n + j`` is DoF ``j`` of the
    ``r``-th difference. Shape ``((T − order)·n, T·n)``.
    """
    if order not in (1, 2):
        raise ValueError("difference_matrix: order must be 1 or 2")
    if T <= order:
        return sp.csr_matrix((0, T * n))
    stencil = [-1.0, 1.0] if order == 1 else [1.0, -2.0, 1.0]
    D = sp.diags(stencil, list(range(order + 1)), shape=(T - order, T))
    return sp.kron(D, sp.identity(n), format="csr")


def _per_dof(w, n: int, what: str) -> np.ndarray:
    w = np.broadcast_to(np.asarray(w, dtype=float), (n,)).copy()
    if np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ValueError(f"{what}: weights must be finite and >= 0")
    return w


def smoothness_cost(T: int, n: int, vel_weights, acc_weights) -> sp.csc_matrix:
    """``P`` with ``½ xᵀPx = Σ_t ‖W_v δq_t‖² + Σ_t ‖W_a δ²q_t‖²`` (paper eq. objective).

    ``vel_weights``/``acc_weights`` are the diagonals of ``W_v``/``W_a`` (scalar or one per
    DoF); they enter squared. A TrajOpt-style cost coefficient ``k`` (cost ``k·δq²``, the
    the authors' "coefficient 5", docs/reference-setup.md) corresponds to a weight ``sqrt(k)``.
    """
    wv = _per_dof(vel_weights, n, "smoothness_cost vel_weights")
    wa = _per_dof(acc_weights, n, "smoothness_cost acc_weights")
    D1 = difference_matrix(T, n, 1)
    D2 = difference_matrix(T, n, 2)
    P = D1.T @ sp.diags(np.tile(wv**2, max(T - 1, 0))) @ D1
    P = P + D2.T @ sp.diags(np.tile(wa**2, max(T - 2, 0))) @ D2
    return (2.0 * P).tocsc()


def quadratic_cost(P: sp.spmatrix, c: np.ndarray | None, x: np.ndarray) -> tuple[float, np.ndarray]:
    """Value and gradient of ``½ xᵀPx + cᵀx`` (``P`` symmetric)."""
    Px = P @ x
    value = 0.5 * float(x @ Px)
    grad = Px
    if c is not None:
        value += float(c @ x)
        grad = grad + c
    return value, grad


def _limit_rows(T: int, n: int, order: int, max_step, name: str) -> LinearConstraints:
    lim = np.broadcast_to(np.asarray(max_step, dtype=float), (n,))
    if np.any(np.isnan(lim)) or np.any(lim < 0):
        raise ValueError(f"{name}: limits must be >= 0 (inf for none)")
    D = difference_matrix(T, n, order)
    keep_dof = np.isfinite(lim)
    reps = max(T - order, 0)
    keep = np.tile(keep_dof, reps)
    bound = np.tile(lim, reps)[keep]
    return LinearConstraints(D[keep], -bound, bound)


def velocity_limit_rows(T: int, n: int, max_step) -> LinearConstraints:
    """``|q_{t+1,j} − q_{t,j}| ≤ max_step_j`` (per waypoint step, not per second; a DoF
    with an infinite limit gets no rows)."""
    return _limit_rows(T, n, 1, max_step, "velocity_limit_rows")


def acceleration_limit_rows(T: int, n: int, max_step) -> LinearConstraints:
    """``|q_{t+1,j} − 2q_{t,j} + q_{t−1,j}| ≤ max_step_j`` (per waypoint step²)."""
    return _limit_rows(T, n, 2, max_step, "acceleration_limit_rows")


def fixed_waypoint_rows(T: int, n: int, t: int, q) -> LinearConstraints:
    """Equality rows ``x[t*n:(t+1)*n] = q``. Pinning through bounds
    (:func:`pin_waypoint`) is exact and adds no rows; prefer it."""
    if not -T <= t < T:
        raise ValueError("fixed_waypoint_rows: waypoint index out of range")
    t %= T
    q = np.asarray(q, dtype=float).reshape(n)
    A = sp.csr_matrix((np.ones(n), (np.arange(n), t * n + np.arange(n))), shape=(n, T * n))
    return LinearConstraints(A, q.copy(), q.copy())


def stack_linear(*blocks: LinearConstraints | None) -> LinearConstraints | None:
    """Stack several :class:`LinearConstraints` (``None`` entries are skipped)."""
    blocks = [b for b in blocks if b is not None and b.rows > 0]
    if not blocks:
        return None
    return LinearConstraints(
        sp.vstack([b.A for b in blocks], format="csr"),
        np.concatenate([b.l for b in blocks]),
        np.concatenate([b.u for b in blocks]),
    )


def waypoint_bounds(T: int, qmin, qmax) -> tuple[np.ndarray, np.ndarray]:
    """Joint limits repeated for every waypoint."""
    qmin = np.asarray(qmin, dtype=float).reshape(-1)
    qmax = np.asarray(qmax, dtype=float).reshape(-1)
    if qmin.shape != qmax.shape or np.any(qmin > qmax):
        raise ValueError("waypoint_bounds: need qmin <= qmax of equal length")
    return np.tile(qmin, T), np.tile(qmax, T)


def pin_waypoint(lb: np.ndarray, ub: np.ndarray, n: int, t: int, q) -> tuple[np.ndarray, np.ndarray]:
    """Copies of ``lb``/``ub`` with waypoint ``t`` fixed to ``q`` (exact; no extra rows)."""
    T = lb.size // n
    if not -T <= t < T:
        raise ValueError("pin_waypoint: waypoint index out of range")
    t %= T
    lb = lb.copy()
    ub = ub.copy()
    lb[t * n : (t + 1) * n] = q
    ub[t * n : (t + 1) * n] = q
    return lb, ub


# --------------------------------------------------------------------------------------
# The solver
# --------------------------------------------------------------------------------------


class _Groups:
    """Stacked evaluation of all eq (or all ineq) groups on one fixed CSR pattern."""

    def __init__(self, groups: list[ConstraintGroup], n_vars: int):
        self.groups = groups
        self.n_vars = n_vars
        self.row_slices = []
        self.nz_slices = []
        indptr = [np.zeros(1, np.int64)]
        indices = []
        r0 = z0 = 0
        weights = []
        self.gather = []  # per group: (rows, cols) to gather from a dense Jacobian
        for g in groups:
            p = g.pattern
            if p.nnz and (p.indices.min() < 0 or p.indices.max() >= n_vars):
                raise ValueError(f"ConstraintGroup {g.name!r}: pattern column out of range")
            rows_of = p.row_of_entry()
            if p.nnz and np.unique(rows_of * n_vars + p.indices).size != p.nnz:
                raise ValueError(f"ConstraintGroup {g.name!r}: duplicate column in a pattern row")
            self.row_slices.append(slice(r0, r0 + p.rows))
            self.nz_slices.append(slice(z0, z0 + p.nnz))
            self.gather.append((rows_of, p.indices))
            indptr.append(p.indptr[1:] + z0)
            indices.append(p.indices)
            weights.append(np.full(p.rows, g.weight))
            r0 += p.rows
            z0 += p.nnz
        self.m = r0
        self.nnz = z0
        self.indptr = np.concatenate(indptr)
        self.indices = np.concatenate(indices) if indices else np.zeros(0, np.int64)
        self.row_weights = np.concatenate(weights) if weights else np.zeros(0)
        self.J = sp.csr_matrix((np.zeros(self.nnz), self.indices, self.indptr), shape=(self.m, n_vars))
        self.jac_buf = np.zeros(self.nnz)  # trial-point Jacobian (filled by eval_values)

    def _check_values(self, g, v):
        v = np.asarray(v, dtype=float).reshape(-1)
        if v.size != g.pattern.rows:
            raise ValueError(f"ConstraintGroup {g.name!r}: returned {v.size} values, pattern has {g.pattern.rows} rows")
        return v

    def _check_jac(self, k, g, jac):
        jac = np.asarray(jac, dtype=float)
        if jac.ndim == 2 and jac.shape == (g.pattern.rows, self.n_vars):
            rows, cols = self.gather[k]
            return jac[rows, cols]
        jac = jac.reshape(-1)
        if jac.size != g.pattern.nnz:
            raise ValueError(
                f"ConstraintGroup {g.name!r}: Jacobian has {jac.size} entries, pattern has {g.pattern.nnz} "
                f"(or pass the dense ({g.pattern.rows}, {self.n_vars}) matrix)"
            )
        return jac

    def eval_values(self, x: np.ndarray, out: np.ndarray) -> bool:
        """Values only (uses ``values`` callbacks where given). Returns True if the
        Jacobian in ``jac_buf`` was also filled (all groups used ``evaluate``)."""
        full = True
        for k, g in enumerate(self.groups):
            if g.values is not None:
                out[self.row_slices[k]] = self._check_values(g, g.values(x))
                full = False
            else:
                v, jac = g.evaluate(x)
                out[self.row_slices[k]] = self._check_values(g, v)
                self.jac_buf[self.nz_slices[k]] = self._check_jac(k, g, jac)
        return full

    def eval_full(self, x: np.ndarray, out_values: np.ndarray, out_jac: np.ndarray) -> None:
        for k, g in enumerate(self.groups):
            v, jac = g.evaluate(x)
            out_values[self.row_slices[k]] = self._check_values(g, v)
            out_jac[self.nz_slices[k]] = self._check_jac(k, g, jac)

    def violation(self, values: np.ndarray, kind: str) -> np.ndarray:
        return np.abs(values) if kind == "eq" else np.maximum(values, 0.0)

    def group_max(self, viol: np.ndarray) -> list[float]:
        return [float(viol[s].max()) if s.stop > s.start else 0.0 for s in self.row_slices]


class _QP:
    """The OSQP problem with a fixed sparsity pattern and index maps into ``A.data``.

    Variables ``z = [x (N), t_eq (m_e), s_in (m_i)]``. Row blocks: box/trust (N), hard
    linear (m_l), eq upper (m_e), eq lower (m_e), ineq (m_i), ineq slack ≥ 0 (m_i).
    """

    def __init__(self, problem: SQPProblem, eq: _Groups, ineq: _Groups, settings: SQPSettings):
        N = problem.n_vars
        me, mi = eq.m, ineq.m
        lin = problem.linear
        ml = lin.rows if lin is not None else 0
        self.N, self.me, self.mi, self.ml = N, me, mi, ml
        nz = N + me + mi
        self.nz = nz

        rows, cols, vals = [], [], []
        # marker order: the entry positions in this COO list, used to find A.data slots
        r = 0
        rows.append(np.arange(N)); cols.append(np.arange(N)); vals.append(np.ones(N))
        r += N
        if ml:
            Al = lin.A.tocoo()
            rows.append(Al.row + r); cols.append(Al.col); vals.append(Al.data.astype(float))
        r += ml
        self.r_lin = slice(N, N + ml)

        def jac_block(G: _Groups, r0: int):
            rr = np.repeat(np.arange(G.m), np.diff(G.indptr)) + r0
            return rr, G.indices.copy()

        starts = {}
        # eq upper: J x - t <= J xk - h
        starts["eq_up"] = sum(len(v) for v in vals)
        rr, cc = jac_block(eq, r)
        rows.append(rr); cols.append(cc); vals.append(np.zeros(eq.nnz))
        rows.append(np.arange(me) + r); cols.append(N + np.arange(me)); vals.append(-np.ones(me))
        self.r_eq_up = slice(r, r + me)
        r += me
        # eq lower: J x + t >= J xk - h
        starts["eq_lo"] = sum(len(v) for v in vals)
        rr, cc = jac_block(eq, r)
        rows.append(rr); cols.append(cc); vals.append(np.zeros(eq.nnz))
        rows.append(np.arange(me) + r); cols.append(N + np.arange(me)); vals.append(np.ones(me))
        self.r_eq_lo = slice(r, r + me)
        r += me
        # ineq: J x - s <= J xk - g
        starts["in"] = sum(len(v) for v in vals)
        rr, cc = jac_block(ineq, r)
        rows.append(rr); cols.append(cc); vals.append(np.zeros(ineq.nnz))
        rows.append(np.arange(mi) + r); cols.append(N + me + np.arange(mi)); vals.append(-np.ones(mi))
        self.r_in = slice(r, r + mi)
        r += mi
        # slack s >= 0
        rows.append(np.arange(mi) + r); cols.append(N + me + np.arange(mi)); vals.append(np.ones(mi))
        self.r_sl = slice(r, r + mi)
        r += mi
        self.m = r

        rows = np.concatenate(rows); cols = np.concatenate(cols); vals = np.concatenate(vals)
        n_entries = rows.size
        markers = np.arange(1, n_entries + 1, dtype=float)
        Am = sp.csc_matrix((markers, (rows, cols)), shape=(self.m, nz))
        Am.sort_indices()
        if Am.nnz != n_entries:
            raise ValueError("internal: duplicate entries in the QP constraint matrix")
        order = Am.data.astype(np.int64) - 1  # A.data[k] comes from COO entry order[k]
        pos = np.empty(n_entries, np.int64)
        pos[order] = np.arange(n_entries)
        self.A_indices = Am.indices.copy()
        self.A_indptr = Am.indptr.copy()
        self.Ax = vals[order].copy()
        self.pos_eq_up = pos[starts["eq_up"] : starts["eq_up"] + eq.nnz]
        self.pos_eq_lo = pos[starts["eq_lo"] : starts["eq_lo"] + eq.nnz]
        self.pos_in = pos[starts["in"] : starts["in"] + ineq.nnz]

        P = sp.csc_matrix(problem.P, dtype=float)
        P = sp.block_diag([P, sp.csc_matrix((me + mi, me + mi))], format="csc")
        self.P = sp.triu(P, format="csc")
        self.P.sort_indices()

        self.c = np.zeros(N) if problem.c is None else np.asarray(problem.c, dtype=float).reshape(N)
        self.q = np.concatenate([self.c, np.zeros(me + mi)])
        self.l = np.full(self.m, -_OSQP_INF)
        self.u = np.full(self.m, _OSQP_INF)
        if ml:
            self.l[self.r_lin] = np.maximum(lin.l, -_OSQP_INF)
            self.u[self.r_lin] = np.minimum(lin.u, _OSQP_INF)
        self.l[self.r_sl] = 0.0
        self.settings = settings
        self.solver = None
        self.eq_w = eq.row_weights
        self.in_w = ineq.row_weights

    def set_penalty(self, mu: float):
        self.q[self.N : self.N + self.me] = mu * self.eq_w
        self.q[self.N + self.me :] = mu * self.in_w

    def set_linearisation(self, eq_jac, eq_rhs, in_jac, in_rhs):
        """``*_rhs = J x_k − value`` for each row."""
        self.Ax[self.pos_eq_up] = eq_jac
        self.Ax[self.pos_eq_lo] = eq_jac
        self.Ax[self.pos_in] = in_jac
        self.u[self.r_eq_up] = eq_rhs
        self.l[self.r_eq_lo] = eq_rhs
        self.u[self.r_in] = in_rhs

    def set_rhs(self, eq_rhs, in_rhs):
        self.u[self.r_eq_up] = eq_rhs
        self.l[self.r_eq_lo] = eq_rhs
        self.u[self.r_in] = in_rhs

    def set_box(self, lo, hi):
        self.l[: self.N] = np.maximum(lo, -_OSQP_INF)
        self.u[: self.N] = np.minimum(hi, _OSQP_INF)

    def solve(self, time_limit: float, matrix_changed: bool):
        s = self.settings
        tl = max(float(time_limit), 1e-6)
        if self.solver is None:
            A = sp.csc_matrix((self.Ax.copy(), self.A_indices.copy(), self.A_indptr.copy()), shape=(self.m, self.nz))
            self.solver = osqp.OSQP()
            # copies: osqp keeps (and later overwrites) the matrices passed to setup
            self.solver.setup(
                self.P.copy(), self.q.copy(), A, self.l.copy(), self.u.copy(),
                verbose=False, eps_abs=s.qp_eps_abs, eps_rel=s.qp_eps_rel,
                max_iter=s.qp_max_iter, polishing=s.qp_polish, time_limit=tl, **s.osqp_settings,
            )
        else:
            if matrix_changed:
                self.solver.update(q=self.q.copy(), l=self.l.copy(), u=self.u.copy(), Ax=self.Ax.copy())
            else:
                self.solver.update(q=self.q.copy(), l=self.l.copy(), u=self.u.copy())
            self.solver.update_settings(time_limit=tl)
        return _osqp_result(self.solver.solve(raise_error=False))


class QPOutcome(enum.Enum):
    """What one QP solve ended in, whichever solver ran it (its own words go in the text)."""

    SOLVED = "solved"
    INACCURATE = "solved inaccurate"
    ITERATION_LIMIT = "maximum iterations reached"  # the iterate is still a step to try
    TIME_LIMIT = "time limit reached"
    INFEASIBLE = "infeasible"
    FAILED = "failed"  # the solver's own error, or no solution and no reason

    @property
    def gives_step(self) -> bool:
        """The solver's point is a step the SQP may try (an iteration-limited interior
        point is one; an infeasible or failed solve leaves nothing to try)."""
        return self in (QPOutcome.SOLVED, QPOutcome.INACCURATE, QPOutcome.ITERATION_LIMIT)


@dataclass(frozen=True)
class _QPResult:
    """One QP solve as the SQP loop reads it: the solver's point (None without one), the
    outcome kind, the solver's own status text (for the history) and its iterations."""

    x: np.ndarray | None
    outcome: QPOutcome
    text: str
    iterations: int = 0

    @property
    def usable(self) -> bool:
        return self.outcome.gives_step and self.x is not None and bool(np.all(np.isfinite(self.x)))


#: OSQP's statuses by kind (the rest — non-convex, interrupted, unsolved — are failures)
_OSQP_OUTCOMES = {
    osqp.SolverStatus.OSQP_SOLVED: QPOutcome.SOLVED,
    osqp.SolverStatus.OSQP_SOLVED_INACCURATE: QPOutcome.INACCURATE,
    osqp.SolverStatus.OSQP_MAX_ITER_REACHED: QPOutcome.ITERATION_LIMIT,
    osqp.SolverStatus.OSQP_TIME_LIMIT_REACHED: QPOutcome.TIME_LIMIT,
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE: QPOutcome.INFEASIBLE,
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE_INACCURATE: QPOutcome.INFEASIBLE,
    osqp.SolverStatus.OSQP_DUAL_INFEASIBLE: QPOutcome.INFEASIBLE,
    osqp.SolverStatus.OSQP_DUAL_INFEASIBLE_INACCURATE: QPOutcome.INFEASIBLE,
}


def _osqp_result(res) -> _QPResult:
    """An OSQP result as a :class:`_QPResult` (its point kept only where it is one)."""
    outcome = _OSQP_OUTCOMES.get(osqp.SolverStatus(res.info.status_val), QPOutcome.FAILED)
    x = np.asarray(res.x, dtype=float) if outcome.gives_step and res.x is not None else None
    return _QPResult(x, outcome, str(res.info.status), int(res.info.iter))


class _SplitQP(_QP):
    """The QP in the form of PIQP and qpsolvers: box/trust rows and ``s >= 0`` become
    variable bounds, the hard linear and inequality rows two-sided rows of ``G``, and each
    equality row one row of ``A z = b`` with a second slack: ``J x - t⁺ + t⁻ = J x_k - h``,
    ``t± >= 0``, each priced as ``t`` (so ``t⁺ + t⁻ = |h + J dx|`` at the optimum). The
    same QP as :class:`_QP`'s two inequality rows ``-t <= h + J dx <= t``, with half the
    rows and those equalities, which an interior-point solver handles without the slack
    and dual pair an inequality row costs: with PIQP 6 % less time a QP on the drawer and
    10 % on the door, whose chains hold 174 equality rows (ten plans each, alternating
    with the two-row form in one process; the same QP counts). ``A`` and ``G`` keep one
    sparsity pattern for the whole solve; their values are gathered from ``Ax`` in place
    through index maps built once (no slicing of the constraint matrix per
    convexification). Variables ``[x, t⁺, s, t⁻]``: the first ``nz`` are :class:`_QP`'s."""

    _G = None

    def _rows(self, rows: np.ndarray, extra: sp.spmatrix) -> tuple[sp.csc_matrix, np.ndarray]:
        """Rows ``rows`` of the constraint matrix with the columns ``extra`` appended, and
        where each of its first values comes from in ``Ax`` (the appended ones are fixed)."""
        marker = sp.csc_matrix((np.arange(1.0, self.Ax.size + 1), self.A_indices, self.A_indptr),
                               shape=(self.m, self.nz))[rows].tocsc()
        marker.sort_indices()
        gather = marker.data.astype(np.int64) - 1
        M = sp.hstack([sp.csc_matrix((self.Ax[gather], marker.indices, marker.indptr), shape=marker.shape), extra],
                      format="csc")
        return M, gather

    def _split(self, matrix_changed: bool):
        """``(A, b, G, l, u, xl, xu, c)`` of the current QP (``±inf`` where a side is open;
        ``A`` and ``b`` None without equality rows)."""
        N, nz, me = self.N, self.nz, self.me
        if self._G is None:
            self._g_rows = np.concatenate([np.arange(self.r_lin.start, self.r_lin.stop),
                                           np.arange(self.r_in.start, self.r_in.stop)])
            self._eq_rows = np.arange(self.r_eq_up.start, self.r_eq_up.stop)
            self._G, self._G_map = self._rows(self._g_rows, sp.csc_matrix((len(self._g_rows), me)))
            if me:
                self._A, self._A_map = self._rows(self._eq_rows, sp.identity(me, format="csc"))
            P = sp.csc_matrix(self.P + sp.triu(self.P, 1).T)
            self._Pfull = sp.block_diag([P, sp.csc_matrix((me, me))], format="csc")
        elif matrix_changed:
            self._G.data[: self._G_map.size] = self.Ax[self._G_map]
            if me:
                self._A.data[: self._A_map.size] = self.Ax[self._A_map]
        rows = self._g_rows
        l, u = self.l[rows].copy(), self.u[rows].copy()
        l[l <= -_OSQP_INF] = -np.inf
        u[u >= _OSQP_INF] = np.inf
        xl = np.full(nz + me, -np.inf)
        xu = np.full(nz + me, np.inf)
        xl[:N] = np.where(self.l[:N] <= -_OSQP_INF, -np.inf, self.l[:N])
        xu[:N] = np.where(self.u[:N] >= _OSQP_INF, np.inf, self.u[:N])
        xl[N:] = 0.0
        c = np.concatenate([self.q, self.q[N: N + me]])
        A, b = (self._A, self.u[self._eq_rows].copy()) if me else (None, None)
        return A, b, self._G, l, u, xl, xu, c


class _PIQPQP(_SplitQP):
    """The same QP solved by PIQP (sparse proximal interior point; ``qp_solver="piqp"``).

    Added for the trajopt backend: the l1-penalty QPs are LP-like, where OSQP's ADMM
    needed ~1000 iterations (65 ms) per solve on a 30 x 10 door-opening problem while PIQP
    needed 14 (17 ms), with exact solutions. Box/trust rows and ``s >= 0`` become PIQP's
    variable bounds, all other rows two-sided ``G`` rows (:class:`_SplitQP`); the sparsity
    stays fixed, so re-solves are ``update`` calls. PIQP has no time limit: the loop's
    deadline applies between solves.
    """

    def solve(self, time_limit: float, matrix_changed: bool):
        import piqp

        s = self.settings
        A, b, G, l, u, xl, xu, c = self._split(matrix_changed)
        if self.solver is None:
            self.solver = piqp.SparseSolver()
            st = self.solver.settings
            st.verbose = False
            st.eps_abs = s.qp_eps_abs
            st.eps_rel = s.qp_eps_rel
            st.max_iter = min(int(s.qp_max_iter), 250)
            # the equilibration of the first QP serves the later ones, whose Jacobians differ
            # only by the linearisation point: 5 % less time a QP on the door and drawer at
            # the same QP counts (sixteen plans each, alternating), 10 % on tissue_box (four)
            st.preconditioner_reuse_on_update = True
            for k, v in s.osqp_settings.items():  # solver-specific settings, passed as given
                setattr(st, k, v)
            self.solver.setup(self._Pfull, c, A, b, G, l, u, xl, xu)
        else:
            self.solver.update(P=None, c=c, A=A if matrix_changed else None, b=b,
                               G=G if matrix_changed else None, h_l=l, h_u=u, x_l=xl, x_u=xu)
        status = self.solver.solve()
        res = self.solver.result
        outcome = {piqp.PIQP_SOLVED: QPOutcome.SOLVED, piqp.PIQP_MAX_ITER_REACHED: QPOutcome.ITERATION_LIMIT,
                   piqp.PIQP_PRIMAL_INFEASIBLE: QPOutcome.INFEASIBLE, piqp.PIQP_DUAL_INFEASIBLE: QPOutcome.INFEASIBLE,
                   }.get(status, QPOutcome.FAILED)
        x = np.array(res.x) if outcome.gives_step else None
        return _QPResult(x, outcome, f"piqp: {getattr(status, 'name', status)}", int(res.info.iter))


QPSOLVERS_PREFIX = "qpsolvers:"
#: pip packages of the qpsolvers backends smmp names in its errors (the ``qp`` extra has
#: clarabel, highspy and proxsuite); qpsolvers' own documentation lists the others.
QPSOLVERS_PACKAGES = {"clarabel": "clarabel", "highs": "highspy", "proxqp": "proxsuite", "daqp": "daqp",
                      "quadprog": "quadprog", "qpalm": "qpalm", "scs": "scs", "ecos": "ecos", "cvxopt": "cvxopt",
                      "osqp": "osqp", "piqp": "piqp", "gurobi": "gurobipy", "mosek": "mosek", "hpipm": "hpipm-python",
                      "qpswift": "qpSWIFT", "kvxopt": "kvxopt", "copt": "coptpy", "qpax": "qpax"}
QP_SOLVERS = ("piqp", "osqp")  # the fast paths; anything else is "qpsolvers:NAME"
#: the keyword argument (seconds) through which qpsolvers passes a time limit on to a
#: solver, for the solvers that have one (each solver's own settings name)
QPSOLVERS_TIME_LIMIT = {"highs": "time_limit", "clarabel": "time_limit", "osqp": "time_limit",
                        "scs": "time_limit_secs", "gurobi": "TimeLimit"}


def qp_solver_problem(name: str) -> str:
    """Why ``qp_solver = name`` cannot run here (one line), or ``""`` when it can.

    ``piqp`` and ``osqp`` are the fast paths; ``qpsolvers:NAME`` runs the same SQP through
    any solver qpsolvers offers. A name qpsolvers does not know, or one whose package is not
    installed, is explained with the pip package (or the extra) that installs it."""
    if name in QP_SOLVERS:
        return ""
    if not name.startswith(QPSOLVERS_PREFIX):
        return f"{name!r} is not one of: {', '.join(QP_SOLVERS)}, {QPSOLVERS_PREFIX}NAME (any solver qpsolvers offers)"
    solver = name[len(QPSOLVERS_PREFIX):]
    import qpsolvers
    import qpsolvers.solvers

    known = sorted(n[: -len("_solve_problem")] for n in dir(qpsolvers.solvers) if n.endswith("_solve_problem"))
    if solver not in known:
        return f"{name!r}: qpsolvers has no solver {solver!r}; it knows: {', '.join(known)}"
    if solver not in qpsolvers.available_solvers:
        package = QPSOLVERS_PACKAGES.get(solver)
        how = (f"pip install 'smmp[qp]'" if solver in ("clarabel", "highs", "proxqp") else
               f"pip install {package}" if package else "install its package (see qpsolvers' documentation)")
        return f"{name!r}: the {solver} solver is not installed; {how}"
    return ""


class _QpsolversQP(_SplitQP):
    """The same QP through any solver of qpsolvers (``qp_solver="qpsolvers:NAME"``).

    qpsolvers takes one-sided rows: the two-sided rows of :class:`_SplitQP` become
    ``G z <= h`` (their finite sides), equality rows ``A z = b``, bounds stay bounds. Each
    QP is a new ``solve_problem`` call (qpsolvers keeps no solver between calls), warm
    started from the previous QP's solution (``initvals``; solvers that cannot use it
    ignore it). ``osqp_settings`` are passed to the solver as keyword arguments. The time
    left before the loop's deadline is passed on as the solver's own time limit where it
    has one (:data:`QPSOLVERS_TIME_LIMIT`; HiGHS took minutes on one door QP without it);
    for the others the deadline applies between solves only.
    """

    def __init__(self, problem, eq, ineq, settings):
        super().__init__(problem, eq, ineq, settings)
        self.name = settings.qp_solver[len(QPSOLVERS_PREFIX):]
        self._x = None

    def solve(self, time_limit: float, matrix_changed: bool):
        import qpsolvers

        A_eq, b_eq, G, l, u, xl, xu, c = self._split(matrix_changed)
        eq = np.isfinite(l) & (l == u)
        up, lo = np.isfinite(u) & ~eq, np.isfinite(l) & ~eq
        rows_up, rows_lo, rows_eq = np.nonzero(up)[0], np.nonzero(lo)[0], np.nonzero(eq)[0]
        Gr = G.tocsr()
        ineq = sp.vstack([Gr[rows_up], -Gr[rows_lo]], format="csc")
        h = np.concatenate([u[rows_up], -l[rows_lo]])
        blocks = ([A_eq] if A_eq is not None else []) + ([Gr[rows_eq]] if len(rows_eq) else [])
        A = sp.vstack(blocks, format="csc") if blocks else None
        b = np.concatenate(([b_eq] if b_eq is not None else []) + [u[rows_eq]]) if blocks else None
        qp = qpsolvers.Problem(self._Pfull, c, ineq, h, A, b, xl, xu)
        options = dict(self.settings.osqp_settings)
        limit = QPSOLVERS_TIME_LIMIT.get(self.name)
        if limit is not None:
            options[limit] = min(max(float(time_limit), 1e-3), float(options.get(limit, np.inf)))
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():  # "warm-start values are not available for this solver", per QP
                warnings.filterwarnings("ignore", message=".*warm.start.*", category=UserWarning)
                sol = qpsolvers.solve_problem(qp, solver=self.name, initvals=self._x, **options)
        except Exception as exc:  # a backend's own error on this QP: a failed solve, not a crash
            return _QPResult(None, QPOutcome.FAILED, f"{self.name}: {type(exc).__name__}: {exc}"[:200])
        if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
            if time.perf_counter() - t0 >= time_limit:  # qpsolvers reports no reason: the clock tells
                return _QPResult(None, QPOutcome.TIME_LIMIT, f"{self.name}: no solution within its time limit")
            return _QPResult(None, QPOutcome.FAILED, f"{self.name}: no solution")
        self._x = np.array(sol.x, dtype=float)
        return _QPResult(self._x.copy(), QPOutcome.SOLVED, f"{self.name}: solved")


def _lin_violation(problem: SQPProblem, x: np.ndarray) -> float:
    v = 0.0
    if problem.linear is not None and problem.linear.rows:
        Ax = problem.linear.A @ x
        v = max(v, float(np.max(np.maximum(problem.linear.l - Ax, 0.0), initial=0.0)))
        v = max(v, float(np.max(np.maximum(Ax - problem.linear.u, 0.0), initial=0.0)))
    return v


def _project_linear(problem: SQPProblem, x0, lb, ub, settings, time_limit):
    """Closest point to ``x0`` satisfying bounds and hard linear rows (one QP)."""
    N = problem.n_vars
    lin = problem.linear
    A = sp.vstack([sp.identity(N, format="csr"), lin.A], format="csc")
    l = np.concatenate([np.maximum(lb, -_OSQP_INF), np.maximum(lin.l, -_OSQP_INF)])
    u = np.concatenate([np.minimum(ub, _OSQP_INF), np.minimum(lin.u, _OSQP_INF)])
    solver = osqp.OSQP()
    solver.setup(
        sp.identity(N, format="csc"), -x0.copy(), A, l, u, verbose=False,
        eps_abs=1e-7, eps_rel=1e-7, polishing=True, max_iter=20000, time_limit=max(time_limit, 1e-6),
    )
    return _osqp_result(solver.solve(raise_error=False))


def solve_sqp(problem: SQPProblem, x0: np.ndarray, settings: SQPSettings | None = None) -> SQPResult:
    """Minimise the problem from the initial guess ``x0``. Never raises for an infeasible
    or unconverged problem (see :class:`SQPResult`); raises ``ValueError`` for malformed
    input (wrong shapes, callback returning the wrong number of values, NaN at ``x0``)."""
    s = settings or SQPSettings()
    t_start = time.perf_counter()
    deadline = t_start + s.time_limit_s
    N = problem.n_vars
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    if x0.size != N:
        raise ValueError(f"solve_sqp: x0 has {x0.size} entries, problem has {N} variables")
    lb = np.full(N, -np.inf) if problem.lb is None else np.asarray(problem.lb, dtype=float).reshape(N)
    ub = np.full(N, np.inf) if problem.ub is None else np.asarray(problem.ub, dtype=float).reshape(N)
    if problem.linear is not None and problem.linear.A.shape[1] != N:
        raise ValueError("solve_sqp: linear constraints have the wrong number of columns")
    P = sp.csr_matrix(problem.P, dtype=float)
    c = None if problem.c is None else np.asarray(problem.c, dtype=float).reshape(N)

    eq = _Groups([g for g in problem.groups if g.kind == "eq"], N)
    ineq = _Groups([g for g in problem.groups if g.kind == "ineq"], N)
    names = [g.name for g in eq.groups] + [g.name for g in ineq.groups]
    if len(set(names)) != len(names):
        raise ValueError("solve_sqp: constraint group names must be unique")
    history: list[QPRecord] = []
    t_cb = 0.0
    t_qp = 0.0
    iterations = 0
    qp_solves = 0

    def finish(x, status, message, merit, mu, eq_v, in_v):
        eq_viol = eq.violation(eq_v, "eq")
        in_viol = ineq.violation(in_v, "ineq")
        viol = dict(zip([g.name for g in eq.groups], eq.group_max(eq_viol)))
        viol.update(zip([g.name for g in ineq.groups], ineq.group_max(in_viol)))
        mv = max(viol.values(), default=0.0)
        feasible = mv <= s.constraint_tolerance
        cost, _ = quadratic_cost(P, c, x)
        return SQPResult(
            x=x.copy(), status=status, converged=(status is SQPStatus.CONVERGED), feasible=feasible,
            violations=viol, max_violation=mv, linear_violation=_lin_violation(problem, x),
            cost=cost, merit=merit, penalty=mu, iterations=iterations, qp_solves=qp_solves,
            time_s=time.perf_counter() - t_start, callback_time_s=t_cb, qp_time_s=t_qp,
            message=message, history=history,
        )

    # ---- a starting point that satisfies the hard constraints -------------------------
    if np.any(lb > ub):
        raise ValueError("solve_sqp: some lb > ub")
    x = np.clip(x0, lb, ub)
    if _lin_violation(problem, x) > 1e-7:
        t0 = time.perf_counter()
        res = _project_linear(problem, x, lb, ub, s, deadline - time.perf_counter())
        t_qp += time.perf_counter() - t0
        qp_solves += 1
        if res.outcome not in (QPOutcome.SOLVED, QPOutcome.INACCURATE) or not res.usable:
            # evaluate at the clipped guess so the report carries violations
            ev, iv = np.zeros(eq.m), np.zeros(ineq.m)
            eq.eval_full(x, ev, np.zeros(eq.nnz))
            ineq.eval_full(x, iv, np.zeros(ineq.nnz))
            status = SQPStatus.TIME_LIMIT if res.outcome is QPOutcome.TIME_LIMIT else SQPStatus.INFEASIBLE
            return finish(x, status, f"hard linear constraints/bounds: {res.text}", np.nan,
                          s.penalty_initial, ev, iv)
        x = np.clip(res.x, lb, ub)

    # ---- evaluate at x -------------------------------------------------------------
    eq_v = np.zeros(eq.m); eq_J = np.zeros(eq.nnz)
    in_v = np.zeros(ineq.m); in_J = np.zeros(ineq.nnz)
    t0 = time.perf_counter()
    eq.eval_full(x, eq_v, eq_J)
    ineq.eval_full(x, in_v, in_J)
    t_cb += time.perf_counter() - t0
    if not (np.all(np.isfinite(eq_v)) and np.all(np.isfinite(in_v))
            and np.all(np.isfinite(eq_J)) and np.all(np.isfinite(in_J))):
        raise ValueError("solve_sqp: constraint callbacks returned non-finite values at the initial guess")

    qp = (_PIQPQP if s.qp_solver == "piqp" else _QpsolversQP if s.qp_solver.startswith(QPSOLVERS_PREFIX)
          else _QP)(problem, eq, ineq, s)
    mu = s.penalty_initial
    qp.set_penalty(mu)
    w_eq, w_in = eq.row_weights, ineq.row_weights

    def penalty_sum(ev, iv):
        return float(w_eq @ np.abs(ev)) + float(w_in @ np.maximum(iv, 0.0))

    def merit_of(x_, ev, iv):
        f, _ = quadratic_cost(P, c, x_)
        return f + mu * penalty_sum(ev, iv)

    def max_viol(ev, iv):
        a = float(np.max(np.abs(ev), initial=0.0))
        b = float(np.max(iv, initial=0.0))
        return max(a, b, 0.0)

    merit = merit_of(x, eq_v, in_v)
    delta = s.trust_region_initial
    matrix_changed = True
    # buffers for trial points
    tv_eq = np.zeros(eq.m); tJ_eq = np.zeros(eq.nnz)
    tv_in = np.zeros(ineq.m); tJ_in = np.zeros(ineq.nnz)
    eq.jac_buf = tJ_eq
    ineq.jac_buf = tJ_in

    while True:  # penalty loop
        inner_done = False
        while not inner_done:
            if iterations >= s.max_iterations:
                return finish(x, SQPStatus.ITERATION_LIMIT, f"{iterations} iterations", merit, mu, eq_v, in_v)
            iterations += 1
            # convexify at x
            eq.J.data[:] = eq_J
            ineq.J.data[:] = in_J
            eq_rhs = eq.J @ x - eq_v
            in_rhs = ineq.J @ x - in_v
            qp.set_linearisation(eq_J, eq_rhs, in_J, in_rhs)
            while True:  # trust-region loop
                remaining = deadline - time.perf_counter()
                if remaining <= 0:
                    return finish(x, SQPStatus.TIME_LIMIT, f"time limit {s.time_limit_s} s", merit, mu, eq_v, in_v)
                qp.set_box(np.maximum(lb, x - delta), np.minimum(ub, x + delta))
                t0 = time.perf_counter()
                res = qp.solve(remaining, matrix_changed)
                t_qp += time.perf_counter() - t0
                matrix_changed = False
                qp_solves += 1
                if not res.usable:
                    if res.outcome is QPOutcome.TIME_LIMIT:
                        return finish(x, SQPStatus.TIME_LIMIT, f"time limit {s.time_limit_s} s (in QP)", merit, mu, eq_v, in_v)
                    # a QP failure at x_k is a numerical problem: shrink and retry
                    if s.record_history:
                        history.append(QPRecord(iterations, mu, delta, np.nan, np.nan, np.nan, False, res.text))
                    delta *= s.trust_shrink
                    if delta < s.trust_region_min:
                        inner_done = True
                        break
                    continue
                x_new = np.clip(res.x[:N], lb, ub)
                dx = x_new - x
                qp_step = float(np.max(np.abs(dx), initial=0.0))
                # model merit at x_new
                lin_eq = eq_v + eq.J @ dx
                lin_in = in_v + ineq.J @ dx
                f_new, _ = quadratic_cost(P, c, x_new)
                model = f_new + mu * (float(w_eq @ np.abs(lin_eq)) + float(w_in @ np.maximum(lin_in, 0.0)))
                predicted = merit - model
                if predicted < s.min_approx_improve or predicted < s.min_approx_improve_frac * abs(merit):
                    if s.record_history:
                        history.append(QPRecord(iterations, mu, delta, predicted, np.nan, np.nan, False, res.text,
                                                step=qp_step))
                    inner_done = True
                    break
                t0 = time.perf_counter()
                full_e = eq.eval_values(x_new, tv_eq)
                full_i = ineq.eval_values(x_new, tv_in)
                t_cb += time.perf_counter() - t0
                if np.all(np.isfinite(tv_eq)) and np.all(np.isfinite(tv_in)):
                    merit_new = f_new + mu * penalty_sum(tv_eq, tv_in)
                else:
                    merit_new = np.inf
                actual = merit - merit_new
                ratio = actual / predicted
                accepted = ratio >= s.improve_ratio_threshold
                if s.record_history:
                    history.append(QPRecord(iterations, mu, delta, predicted, actual, ratio, accepted, res.text,
                                            step=qp_step))
                if (not accepted and s.second_order_correction and eq.m and np.isfinite(merit_new)
                        and float(w_eq @ (np.abs(tv_eq) - np.abs(lin_eq)))
                        > 0.5 * (merit_new - model) / mu):
                    # Second-order correction (Nocedal & Wright §18.3) for equality groups,
                    # tried when they cause most of the model error: the same QP (same
                    # matrix, so no refactorisation) with the equality values taken at the
                    # trial point, h(x_new) + J_k (x - x_new). Fixes steps along curved
                    # equality manifolds (a chain constraint) that the l1 merit would
                    # otherwise reject (the Maratos effect). Inequalities keep their rows.
                    remaining = deadline - time.perf_counter()
                    if remaining > 0:
                        qp.set_rhs(eq.J @ x_new - tv_eq, in_rhs)
                        t0 = time.perf_counter()
                        res2 = qp.solve(remaining, False)
                        t_qp += time.perf_counter() - t0
                        qp_solves += 1
                        qp.set_rhs(eq_rhs, in_rhs)
                        if res2.usable:
                            x_soc = np.clip(res2.x[:N], lb, ub)
                            f_soc, _ = quadratic_cost(P, c, x_soc)
                            t0 = time.perf_counter()
                            full_e = eq.eval_values(x_soc, tv_eq)
                            full_i = ineq.eval_values(x_soc, tv_in)
                            t_cb += time.perf_counter() - t0
                            if np.all(np.isfinite(tv_eq)) and np.all(np.isfinite(tv_in)):
                                actual = merit - (f_soc + mu * penalty_sum(tv_eq, tv_in))
                                ratio = actual / predicted
                                accepted = ratio >= s.improve_ratio_threshold
                                if s.record_history:
                                    history.append(QPRecord(iterations, mu, delta, predicted, actual, ratio,
                                                            accepted, res2.text, soc=True,
                                                            step=float(np.max(np.abs(x_soc - x), initial=0.0))))
                                if accepted:
                                    x_new = x_soc
                                    dx = x_new - x
                if not accepted:
                    # A region the rejected step did not reach gives the same QP step again
                    # (it was not one of the QP's active rows): shrink at once to the first
                    # region that cuts the step, the one halving QP by QP would reach.
                    delta *= s.trust_shrink
                    while delta >= qp_step and delta >= s.trust_region_min:
                        delta *= s.trust_shrink
                    if delta < s.trust_region_min:
                        inner_done = True
                        break
                    continue
                # accept
                step = float(np.max(np.abs(dx), initial=0.0))
                x = x_new
                eq_v[:] = tv_eq
                in_v[:] = tv_in
                t0 = time.perf_counter()
                if full_e:
                    eq_J[:] = tJ_eq
                else:
                    eq.eval_full(x, eq_v, eq_J)
                if full_i:
                    in_J[:] = tJ_in
                else:
                    ineq.eval_full(x, in_v, in_J)
                t_cb += time.perf_counter() - t0
                if not (np.all(np.isfinite(eq_J)) and np.all(np.isfinite(in_J))):
                    raise ValueError("solve_sqp: constraint callbacks returned a non-finite Jacobian")
                merit = merit_of(x, eq_v, in_v)
                matrix_changed = True
                delta = min(delta * s.trust_expand, s.trust_region_max)
                if step < s.step_tolerance:
                    inner_done = True
                break
        # inner loop converged at this penalty
        if max_viol(eq_v, in_v) <= s.constraint_tolerance:
            return finish(x, SQPStatus.CONVERGED, "constraints satisfied, step/improvement small", merit, mu, eq_v, in_v)
        if mu * s.penalty_increase > s.penalty_max * (1 + 1e-12):
            return finish(
                x, SQPStatus.INFEASIBLE,
                f"constraints still violated (max {max_viol(eq_v, in_v):.3g}) at the maximum penalty {mu:g}",
                merit, mu, eq_v, in_v,
            )
        mu *= s.penalty_increase
        qp.set_penalty(mu)
        merit = merit_of(x, eq_v, in_v)
        delta = max(delta, s.trust_region_min / s.trust_shrink * 1.5, s.trust_region_initial * 0.1)
