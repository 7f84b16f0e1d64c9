"""The TrajOpt-style SQP core (smmp/optim/sqp.py), independent of any robot."""

import time

import numpy as np
import pytest
import scipy.sparse as sp

from smmp.optim import bench_sqp, sqp
from smmp.optim.sqp import (
    ConstraintGroup,
    LinearConstraints,
    SparsityPattern,
    SQPProblem,
    SQPSettings,
    acceleration_limit_rows,
    difference_matrix,
    fixed_waypoint_rows,
    pin_waypoint,
    quadratic_cost,
    smoothness_cost,
    solve_sqp,
    stack_linear,
    velocity_limit_rows,
    waypoint_bounds,
)

# ---- objective and linear rows -------------------------------------------------------


def explicit_smoothness(q, wv, wa):
    T = q.shape[0]
    vel = sum(np.sum((wv * (q[t + 1] - q[t])) ** 2) for t in range(T - 1))
    acc = sum(np.sum((wa * (q[t + 1] - 2 * q[t] + q[t - 1])) ** 2) for t in range(1, T - 1))
    return vel + acc


@pytest.mark.parametrize("T,n", [(2, 1), (3, 2), (7, 4), (30, 12)])
def test_objective_matrix_equals_the_explicit_sum(T, n):
    rng = np.random.default_rng(T * 100 + n)
    wv, wa = rng.uniform(0.1, 3.0, n), rng.uniform(0.1, 3.0, n)
    P = smoothness_cost(T, n, wv, wa)
    assert P.shape == (T * n, T * n)
    assert abs(P - P.T).max() < 1e-12
    for _ in range(3):
        q = rng.normal(size=(T, n))
        value, _ = quadratic_cost(P, None, q.ravel())
        assert value == pytest.approx(explicit_smoothness(q, wv, wa), rel=1e-12, abs=1e-12)


def test_objective_gradient_matches_finite_differences():
    T, n = 6, 3
    rng = np.random.default_rng(1)
    P = smoothness_cost(T, n, rng.uniform(0.5, 2, n), rng.uniform(0.5, 2, n))
    c = rng.normal(size=T * n)
    x = rng.normal(size=T * n)
    _, grad = quadratic_cost(P, c, x)
    h = 1e-6
    fd = np.array([
        (quadratic_cost(P, c, x + h * e)[0] - quadratic_cost(P, c, x - h * e)[0]) / (2 * h)
        for e in np.eye(T * n)
    ])
    np.testing.assert_allclose(grad, fd, atol=1e-6)


def test_difference_and_limit_rows():
    T, n = 5, 2
    rng = np.random.default_rng(2)
    q = rng.normal(size=(T, n))
    np.testing.assert_allclose((difference_matrix(T, n, 1) @ q.ravel()).reshape(T - 1, n), np.diff(q, axis=0))
    np.testing.assert_allclose(
        (difference_matrix(T, n, 2) @ q.ravel()).reshape(T - 2, n), q[2:] - 2 * q[1:-1] + q[:-2]
    )
    vel = velocity_limit_rows(T, n, [0.5, np.inf])  # an unlimited DoF gets no rows
    assert vel.rows == T - 1
    np.testing.assert_allclose(vel.u, 0.5)
    acc = acceleration_limit_rows(T, n, 0.3)
    assert acc.rows == (T - 2) * n
    fixed = fixed_waypoint_rows(T, n, -1, [1.0, 2.0])
    np.testing.assert_allclose(fixed.A @ q.ravel(), q[-1])
    np.testing.assert_allclose(fixed.l, [1.0, 2.0])
    both = stack_linear(vel, None, acc)
    assert both.rows == vel.rows + acc.rows
    lb, ub = waypoint_bounds(T, [-1, -2], [1, 2])
    lb, ub = pin_waypoint(lb, ub, n, 0, [0.25, -0.5])
    np.testing.assert_allclose(lb[:2], [0.25, -0.5])
    np.testing.assert_allclose(ub[:2], [0.25, -0.5])
    np.testing.assert_allclose(lb[2:], np.tile([-1, -2], T - 1))


def test_waypoint_pattern_layout():
    p = SparsityPattern.waypoint_rows(4, 3, rows_per_waypoint=2, waypoints=[1, 3], dofs=[0, 2])
    assert p.rows == 4 and p.nnz == 8
    np.testing.assert_array_equal(p.indices, [3, 5, 3, 5, 9, 11, 9, 11])


# ---- the QP assembly ------------------------------------------------------------------


def test_qp_matrix_updates_land_in_the_right_slots():
    """The index maps into A.data reproduce the explicit block matrix."""
    N = 5
    rng = np.random.default_rng(3)
    pe = SparsityPattern.from_rows([[0, 3], [1]])
    pi = SparsityPattern.from_rows([[4, 0, 2], [], [1, 2]])
    dummy = lambda x: (np.zeros(2), np.zeros(3))  # noqa: E731
    groups = [ConstraintGroup("e", "eq", pe, dummy), ConstraintGroup("i", "ineq", pi, dummy)]
    lin = LinearConstraints(sp.csr_matrix(rng.normal(size=(2, N))), -np.ones(2), np.ones(2))
    problem = SQPProblem(P=sp.identity(N), linear=lin, groups=groups)
    eq = sqp._Groups([groups[0]], N)
    ineq = sqp._Groups([groups[1]], N)
    qp = sqp._QP(problem, eq, ineq, SQPSettings())
    je, ji = rng.normal(size=pe.nnz), rng.normal(size=pi.nnz)
    qp.set_linearisation(je, np.zeros(2), ji, np.zeros(3))
    A = sp.csc_matrix((qp.Ax, qp.A_indices, qp.A_indptr), shape=(qp.m, qp.nz)).toarray()
    Je = sp.csr_matrix((je, pe.indices, pe.indptr), shape=(2, N)).toarray()
    Ji = sp.csr_matrix((ji, pi.indices, pi.indptr), shape=(3, N)).toarray()
    Z = np.zeros
    expected = np.block([
        [np.eye(N), Z((N, 2)), Z((N, 3))],
        [lin.A.toarray(), Z((2, 2)), Z((2, 3))],
        [Je, -np.eye(2), Z((2, 3))],
        [Je, np.eye(2), Z((2, 3))],
        [Ji, Z((3, 2)), -np.eye(3)],
        [Z((3, N)), Z((3, 2)), np.eye(3)],
    ])
    np.testing.assert_array_equal(A, expected)


# ---- solving --------------------------------------------------------------------------

T2, N2 = 20, 2
START, GOAL = np.array([-2.0, 0.0]), np.array([2.0, 0.0])


def disc_group(centre=(0.0, 0.0), radius=1.0, jac_scale=1.0):
    centre = np.asarray(centre, float)

    def evaluate(x):
        p = x.reshape(-1, 2)
        d = p - centre
        r = np.linalg.norm(d, axis=1)
        return radius - r, jac_scale * (-d / r[:, None])  # signed-distance inequality

    return ConstraintGroup("disc", "ineq", SparsityPattern.waypoint_rows(T2, N2, 1), evaluate)


def point_problem(groups, *, pin_goal=True, linear=None):
    P = smoothness_cost(T2, N2, 1.0, 1.0)
    lb, ub = waypoint_bounds(T2, [-5, -5], [5, 5])
    lb, ub = pin_waypoint(lb, ub, N2, 0, START)
    if pin_goal:
        lb, ub = pin_waypoint(lb, ub, N2, -1, GOAL)
    return SQPProblem(P=P, lb=lb, ub=ub, linear=linear, groups=groups)


def straight_line(bump=0.1):
    s = np.linspace(0, 1, T2)
    return np.stack([np.linspace(START[0], GOAL[0], T2), bump * np.sin(np.pi * s)], 1).ravel()


def test_point_trajectory_avoids_a_disc():
    problem = point_problem([disc_group()], linear=velocity_limit_rows(T2, N2, 0.5))
    result = solve_sqp(problem, straight_line())
    assert result.status == "converged" and result.converged and result.feasible
    q = result.x.reshape(T2, N2)
    assert np.all(np.linalg.norm(q, axis=1) >= 1.0 - SQPSettings().constraint_tolerance)
    np.testing.assert_array_equal(q[0], START)  # pinned through bounds: exact
    np.testing.assert_array_equal(q[-1], GOAL)
    assert result.violations["disc"] <= 5e-3
    assert np.all(np.abs(np.diff(q, axis=0)) <= 0.5 + 1e-3)
    assert result.iterations >= 2 and result.qp_solves >= result.iterations
    # it went around, not through: the straight line was 0.1 off the centre
    assert np.max(np.abs(q[:, 1])) > 0.9


CIRCLE_RADIUS, CIRCLE_T = 1.5, 8


def circle_problem():
    """8 planar points that must stay on a circle, pulled towards +x; a random start."""

    def on_circle(x):
        p = x.reshape(-1, 2)
        return np.sum(p**2, axis=1) - CIRCLE_RADIUS**2, 2 * p

    group = ConstraintGroup("circle", "eq", SparsityPattern.waypoint_rows(CIRCLE_T, 2, 1), on_circle)
    problem = SQPProblem(P=smoothness_cost(CIRCLE_T, 2, 1.0, 0.5), c=np.tile([-1.0, 0.0], CIRCLE_T), groups=[group])
    return problem, np.random.default_rng(4).normal(size=CIRCLE_T * 2)


def test_points_on_a_circle_equality():
    radius, T, n = CIRCLE_RADIUS, CIRCLE_T, 2
    result = solve_sqp(*circle_problem())
    assert result.converged
    r = np.linalg.norm(result.x.reshape(T, n), axis=1)
    np.testing.assert_allclose(r, radius, atol=5e-3)
    assert result.violations["circle"] <= 5e-3


def test_dense_jacobians_are_accepted():
    def goal(x):
        J = np.zeros((2, x.size))
        J[0, 2 * 5], J[1, 2 * 5 + 1] = 1.0, 1.0
        return x[10:12] - np.array([0.5, 0.5]), J

    pattern = SparsityPattern.waypoint_rows(T2, N2, 2, waypoints=[5])
    problem = point_problem([ConstraintGroup("goal", "eq", pattern, goal)])
    result = solve_sqp(problem, straight_line())
    assert result.converged
    np.testing.assert_allclose(result.x[10:12], [0.5, 0.5], atol=5e-3)


def test_values_callback_is_used_for_trial_points():
    calls = {"evaluate": 0, "values": 0}
    base = disc_group()

    def evaluate(x):
        calls["evaluate"] += 1
        return base.evaluate(x)

    def values(x):
        calls["values"] += 1
        return base.evaluate(x)[0]

    group = ConstraintGroup("disc", "ineq", base.pattern, evaluate, values=values)
    result = solve_sqp(point_problem([group]), straight_line())
    assert result.converged
    accepted = sum(h.accepted for h in result.history)
    assert calls["evaluate"] == 1 + accepted  # initial guess + each accepted point
    assert calls["values"] == sum(np.isfinite(h.actual) for h in result.history)


def test_trust_region_shrinks_on_a_bad_model():
    # the Jacobian points the wrong way: every predicted improvement is a lie
    problem = point_problem([disc_group(jac_scale=-1.0)])
    settings = SQPSettings(max_iterations=5)
    result = solve_sqp(problem, straight_line(), settings)
    rejected = [i for i, h in enumerate(result.history) if not h.accepted and np.isfinite(h.ratio)]
    assert rejected, "expected rejected steps"
    for i in rejected:
        assert result.history[i].ratio < settings.improve_ratio_threshold
        nxt = result.history[i + 1] if i + 1 < len(result.history) else None
        if nxt is not None and not nxt.soc and nxt.penalty == result.history[i].penalty:
            assert nxt.trust_region == pytest.approx(0.5 * result.history[i].trust_region)
    assert not result.converged


def test_a_rejected_step_is_never_solved_again_in_a_region_that_contains_it():
    # halving the region until it cuts the rejected step, at once: a region the step did
    # not reach would give the same QP step and the same rejection
    problem, x0 = bench_sqp.build_problem(10)
    result = solve_sqp(problem, x0, SQPSettings(qp_solver="piqp"))
    assert result.converged
    plain = [h for h in result.history if not h.soc]  # a correction re-solves the same region
    pairs = [(h, nxt) for h, nxt in zip(plain, plain[1:])
             if not h.accepted and np.isfinite(h.ratio) and nxt.iteration == h.iteration and nxt.penalty == h.penalty]
    assert pairs, "expected rejected steps"
    short = 0
    for h, nxt in pairs:
        assert nxt.trust_region < h.step  # cuts the step
        assert nxt.trust_region >= 0.5 * min(h.step, h.trust_region) - 1e-12  # no smaller than halving gives
        short += h.step < 0.5 * h.trust_region
    assert short, "expected a rejected step the region did not reach"


def test_trust_region_expands_after_good_steps():
    result = solve_sqp(point_problem([disc_group()]), straight_line())
    h = result.history
    assert h[0].accepted and h[1].trust_region == pytest.approx(1.5 * h[0].trust_region)


def test_time_limit_is_respected():
    base = disc_group()

    def slow(x):
        time.sleep(0.02)
        return base.evaluate(x)

    group = ConstraintGroup("disc", "ineq", base.pattern, slow)
    settings = SQPSettings(time_limit_s=0.1, max_iterations=10_000, min_approx_improve=-np.inf,
                           min_approx_improve_frac=-np.inf, step_tolerance=0.0, trust_region_initial=1e-3)
    result = solve_sqp(point_problem([group]), straight_line(), settings)
    assert result.status == "time_limit" and not result.converged
    assert result.time_s < 5.0  # generous: the limit is checked every iteration
    assert np.all(np.isfinite(result.x))


def test_iteration_limit():
    result = solve_sqp(point_problem([disc_group()]), straight_line(), SQPSettings(max_iterations=1))
    assert result.status == "iteration_limit" and result.iterations == 1 and not result.converged


def test_infeasible_constraints_are_reported_not_raised():
    def both_sides(x):
        # x0 >= 1 and x0 <= -1 at the same time
        J = np.zeros((2, x.size))
        J[0, 0], J[1, 0] = -1.0, 1.0
        return np.array([1.0 - x[0], x[0] + 1.0]), J

    group = ConstraintGroup("contradiction", "ineq", SparsityPattern.dense(2, 4), both_sides)
    result = solve_sqp(SQPProblem(P=sp.identity(4), groups=[group]), np.zeros(4))
    assert result.status == "infeasible" and not result.converged and not result.feasible
    assert result.violations["contradiction"] >= 0.99
    assert result.max_violation == result.violations["contradiction"]


def test_unreachable_equality_within_bounds_is_infeasible():
    def far_circle(x):
        return np.array([x @ x - 100.0]), 2 * x[None, :]

    group = ConstraintGroup("far", "eq", SparsityPattern.dense(1, 2), far_circle)
    problem = SQPProblem(P=sp.identity(2), lb=-np.ones(2), ub=np.ones(2), groups=[group])
    result = solve_sqp(problem, np.array([0.3, 0.2]))
    assert result.status == "infeasible"
    assert result.violations["far"] == pytest.approx(98.0, abs=1e-3)  # best is a corner: 100 - 2
    assert np.all(np.abs(result.x) <= 1.0)


def test_inconsistent_hard_linear_constraints_are_infeasible():
    lin = stack_linear(fixed_waypoint_rows(T2, N2, 0, START), fixed_waypoint_rows(T2, N2, 0, GOAL))
    problem = SQPProblem(P=smoothness_cost(T2, N2, 1, 1), linear=lin, groups=[disc_group()])
    result = solve_sqp(problem, straight_line())
    assert result.status == "infeasible" and "linear" in result.message


def test_initial_guess_is_projected_onto_hard_linear_constraints():
    lin = stack_linear(fixed_waypoint_rows(T2, N2, 0, START + [0.0, 0.5]), velocity_limit_rows(T2, N2, 0.5))
    problem = SQPProblem(P=smoothness_cost(T2, N2, 1, 1), linear=lin, groups=[disc_group()])
    result = solve_sqp(problem, straight_line())
    assert result.converged
    np.testing.assert_allclose(result.x[:2], START + [0.0, 0.5], atol=1e-4)
    assert result.linear_violation < 1e-3


def test_active_velocity_limits_hold():
    # 13 steps of at most 0.31 in x for a 4 m trip: the limits bind
    T, n = 14, 2
    lin = velocity_limit_rows(T, n, 0.31)
    lb, ub = waypoint_bounds(T, [-5, -5], [5, 5])
    lb, ub = pin_waypoint(lb, ub, n, 0, START)
    lb, ub = pin_waypoint(lb, ub, n, -1, GOAL)
    g = disc_group(radius=0.5)
    g = ConstraintGroup("disc", "ineq", SparsityPattern.waypoint_rows(T, n, 1), g.evaluate)
    problem = SQPProblem(P=smoothness_cost(T, n, 1, 1), lb=lb, ub=ub, linear=lin, groups=[g])
    x0 = np.stack([np.linspace(-2, 2, T), 0.1 * np.sin(np.linspace(0, np.pi, T))], 1).ravel()
    result = solve_sqp(problem, x0)
    assert result.converged
    steps = np.abs(np.diff(result.x.reshape(T, n), axis=0))
    assert steps.max() > 0.305  # active
    assert result.linear_violation < 1e-3


def test_determinism():
    problem = point_problem([disc_group()])
    a = solve_sqp(problem, straight_line())
    b = solve_sqp(problem, straight_line())
    np.testing.assert_array_equal(a.x, b.x)
    assert a.iterations == b.iterations and a.qp_solves == b.qp_solves


def test_malformed_callbacks_raise_value_error():
    bad = ConstraintGroup("bad", "ineq", SparsityPattern.waypoint_rows(T2, N2, 1), lambda x: (np.zeros(3), np.zeros(6)))
    with pytest.raises(ValueError, match="bad"):
        solve_sqp(point_problem([bad]), straight_line())
    with pytest.raises(ValueError):
        ConstraintGroup("k", "maybe", SparsityPattern.dense(1, 1), lambda x: None)
    with pytest.raises(ValueError, match="duplicate"):
        dup = ConstraintGroup("dup", "eq", SparsityPattern.from_rows([[0, 0]]), lambda x: (np.zeros(1), np.zeros(2)))
        solve_sqp(point_problem([dup]), straight_line())


def test_second_order_correction_speeds_up_sliding_along_an_equality_manifold():
    # points pulled along a circle they must stay on: plain l1-SQP rejects tangent steps
    problem, x0 = circle_problem()
    with_soc = solve_sqp(problem, x0, SQPSettings(max_iterations=60))
    without = solve_sqp(problem, x0, SQPSettings(max_iterations=60, second_order_correction=False))
    assert with_soc.converged
    assert any(h.soc and h.accepted for h in with_soc.history)
    assert with_soc.iterations < without.iterations


# -- every QP solver one parameter away ------------------------------------------------

def test_qpsolvers_backends_solve_the_same_sqp_as_piqp():
    pytest.importorskip("clarabel")
    from smmp.optim import bench_sqp

    problem, x0 = bench_sqp.build_problem(20)
    ref = solve_sqp(problem, x0, SQPSettings(qp_solver="piqp"))
    got = solve_sqp(problem, x0, SQPSettings(qp_solver="qpsolvers:clarabel"))
    assert ref.converged and got.converged and got.feasible
    assert got.cost == pytest.approx(ref.cost, rel=1e-3)
    # the two-sided rows became one-sided ones: the hard velocity limits still hold
    assert got.linear_violation <= 1e-6
    # and equality rows (a pinned waypoint through rows, not bounds) reach qpsolvers as A z = b
    pinned = sqp.stack_linear(problem.linear, sqp.fixed_waypoint_rows(20, bench_sqp.N_DOF, 1, x0.reshape(20, -1)[1]))
    with_eq = SQPProblem(P=problem.P, lb=problem.lb, ub=problem.ub, linear=pinned, groups=problem.groups)
    r = solve_sqp(with_eq, x0, SQPSettings(qp_solver="qpsolvers:clarabel"))
    assert r.feasible and np.max(np.abs(r.x.reshape(20, -1)[1] - x0.reshape(20, -1)[1])) < 1e-6


def test_a_qpsolvers_solver_gets_the_time_left_as_its_own_time_limit(monkeypatch):
    # one QP of a slow solver must not outlast the budget (HiGHS took minutes on one door QP)
    pytest.importorskip("highspy")
    import qpsolvers

    problem, x0 = bench_sqp.build_problem(20)
    asked = []

    def stalls_until_its_limit(qp, solver, initvals=None, **options):
        asked.append((solver, options))
        time.sleep(options["time_limit"])
        return qpsolvers.Solution(qp)  # nothing found

    monkeypatch.setattr(qpsolvers, "solve_problem", stalls_until_its_limit)
    t0 = time.perf_counter()
    r = solve_sqp(problem, x0, SQPSettings(qp_solver="qpsolvers:highs", time_limit_s=0.3))
    assert r.status == "time_limit" and time.perf_counter() - t0 < 1.0
    assert len(asked) == 1 and asked[0][0] == "highs" and 0 < asked[0][1]["time_limit"] <= 0.3


@pytest.mark.parametrize("outcome, text, status", [
    (sqp.QPOutcome.TIME_LIMIT, "piqp: stopped", "time_limit"),  # the kind decides, whatever the words
    (sqp.QPOutcome.FAILED, "no time limit was set", "infeasible"),  # ... and words alone decide nothing
])
def test_the_sqp_reads_a_qp_s_outcome_kind_not_its_text(monkeypatch, outcome, text, status):
    problem, x0 = bench_sqp.build_problem(20)
    monkeypatch.setattr(sqp._PIQPQP, "solve", lambda self, limit, changed: sqp._QPResult(None, outcome, text))
    r = solve_sqp(problem, x0, SQPSettings(qp_solver="piqp", max_iterations=5, penalty_max=1.0))
    assert r.status == status


def test_osqp_s_infeasible_status_is_the_infeasible_kind():
    # x >= 1 and x <= -1 as hard linear rows: the projection QP (OSQP) proves it infeasible
    A = sp.csr_matrix(np.array([[1.0], [1.0]]))
    problem = SQPProblem(P=sp.identity(1), linear=LinearConstraints(A, np.array([1.0, -np.inf]),
                                                                   np.array([np.inf, -1.0])))
    res = sqp._project_linear(problem, np.zeros(1), np.full(1, -np.inf), np.full(1, np.inf), SQPSettings(), 5.0)
    assert res.outcome is sqp.QPOutcome.INFEASIBLE and res.x is None and not res.usable


@pytest.mark.parametrize("name, fragment", [
    ("gurobi", "'gurobi' is not one of: piqp, osqp, qpsolvers:NAME"),
    ("qpsolvers:nosuch", "qpsolvers has no solver 'nosuch'; it knows: clarabel,"),
])
def test_an_unknown_qp_solver_is_one_line_naming_the_choices(name, fragment):
    why = sqp.qp_solver_problem(name)
    assert fragment in why and "\n" not in why
    with pytest.raises(ValueError, match="qp_solver"):
        SQPSettings(qp_solver=name)


def test_a_qpsolvers_solver_that_is_not_installed_says_which_package_installs_it(monkeypatch):
    import qpsolvers

    monkeypatch.setattr(qpsolvers, "available_solvers", [s for s in qpsolvers.available_solvers if s != "clarabel"])
    assert sqp.qp_solver_problem("qpsolvers:clarabel") == (
        "'qpsolvers:clarabel': the clarabel solver is not installed; pip install 'smmp[qp]'")
    monkeypatch.setattr(qpsolvers, "available_solvers", [s for s in qpsolvers.available_solvers if s != "quadprog"])
    assert sqp.qp_solver_problem("qpsolvers:quadprog").endswith("pip install quadprog")
    assert sqp.qp_solver_problem("piqp") == sqp.qp_solver_problem("osqp") == ""
