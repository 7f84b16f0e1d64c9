"""The ``trajopt`` motion backend: the assembled SQP problem, and what it returns.

Small AKRs built in code: a round base-only robot among walls with a doorway, and the
synthetic arm holding a door (chain constraint) from ``test_akr``.
"""

import dataclasses

import numpy as np
import pytest

from smmp.basegrid import Box2D, OccupancyGrid, blocked_predicate
from smmp.kinematics.akr import build_akr
from smmp.kinematics.fk import transform
from smmp.kinematics.tree import Box, Geometry, KinematicTree, Link, Sphere
from smmp.motion import Failure, InitialGuess, JointGoal, MotionProblem, MotionQuery, PoseGoal, SceneContext, Trajectory
from smmp.validate import validate
from smmp_initialisers.astar import AStarInitialiser
from smmp_trajopt.backend import TrajOptBackend, TrajOptProblem, TrajOptSettings
from tests.test_akr import WALL, door, grasp, synthetic_arm

RADIUS = 0.25
# a wall along y at x = 0 with a 0.8 m doorway around y = 0 (wall pieces y > 0.4 and y < -0.4)
WALLS = [
    ("wall_left", Box((0.2, 3.6, 1.0)), transform([0.0, 2.2, 0.5])),
    ("wall_right", Box((0.2, 3.6, 1.0)), transform([0.0, -2.2, 0.5])),
]


def round_robot() -> KinematicTree:
    t = KinematicTree("disc", "base_link")
    t.add_link(Link("base_link", [Geometry(Sphere(RADIUS), transform([0, 0, 0.3]))]))
    return t


def doorway_problem(goal_xy=(2.0, 1.5), static=WALLS) -> MotionProblem:
    akr = build_akr(round_robot(), "base_link", static=static)
    q0 = np.array([-2.0, 1.5, 0.0])
    goal = JointGoal(("base_x", "base_y"), tuple(goal_xy), 0.02)
    boxes = [Box2D((float(T[0, 3]), float(T[1, 3])), (s.size[0] / 2, s.size[1] / 2)) for _, s, T in static]
    grid = OccupancyGrid.from_predicate((-4, -4), (4, 4), blocked_predicate(boxes, footprint=RADIUS + 0.05), 0.1)
    return MotionProblem("go", akr, q0, goal, safety_distance=0.03, scene=SceneContext(grid=grid))


def doorway_query(goal_xy=(2.0, 1.5), seed=0, budget=30.0) -> MotionQuery:
    return MotionQuery(np.array([*goal_xy, 0.0]), budget, seed)


def door_problem() -> MotionProblem:
    base_q, arm_q = np.array([3.9, -0.5, 0.2]), np.array([0.1, 0.3, -0.6, 0.2, 0.4])
    values = {"hinge": 0.3, "latch": -0.1, "flap_hinge": 0.5}
    obj = grasp(synthetic_arm(), "tool0", base_q, arm_q, door(), transform([0, 0, 0]), values, "handle")
    akr = build_akr(synthetic_arm(), "tool0", obj=obj, static=[WALL])
    q0 = akr.q_from(base_q, arm_q)
    pose = akr.compiled.link_pose(q0, "tool0") @ transform([0.05, 0.02, -0.03], [0.1, 0, 0.05])
    return MotionProblem("open", akr, q0, PoseGoal("tool0", pose, 0.01, 0.05), safety_distance=0.05)


def dense_jacobian(group, x):
    values, jac = group.evaluate(x)
    J = np.zeros((group.pattern.rows, len(x)))
    J[group.pattern.row_of_entry(), group.pattern.indices] = np.asarray(jac, dtype=float).ravel()
    return np.asarray(values, dtype=float), J


def fd_jacobian(group, x, eps=1e-6):
    J = np.zeros((group.pattern.rows, len(x)))
    for i in range(len(x)):
        d = np.zeros(len(x))
        d[i] = eps
        J[:, i] = (group.evaluate(x + d)[0] - group.evaluate(x - d)[0]) / (2 * eps)
    return J


def test_chain_goal_and_collision_jacobians_match_finite_differences():
    problem = door_problem()
    tp = TrajOptProblem(problem, TrajOptSettings(waypoints=4, collision_margin=2.0, segment_samples=1))
    rng = np.random.default_rng(3)
    W = np.repeat(problem.q_start[None], 4, axis=0) + rng.normal(0, 0.02, (4, problem.akr.nq))
    W[0] = problem.q_start
    x = W.ravel()
    names = {g.name for g in tp.sqp.groups}
    assert names == {"goal", "chain", "collision", "collision_between"}
    for group in tp.sqp.groups:
        values, J = dense_jacobian(group, x)
        assert values.shape == (group.pattern.rows,)
        if group.name.startswith("collision"):
            used = values > -1.0  # unused slots are zero rows
            assert used.any(), "the wall should be within the margin"
        assert np.allclose(J, fd_jacobian(group, x), atol=2e-5), group.name


def test_collision_rows_of_a_round_base_near_a_wall_match_finite_differences():
    problem = doorway_problem()
    tp = TrajOptProblem(problem, TrajOptSettings(waypoints=3, segment_samples=2, collision_slots=3))
    x = np.array([[-2.0, 1.5, 0.0], [-0.3, 0.6, 0.1], [-0.25, -0.2, 0.0]]).ravel()
    for group in tp.sqp.groups:
        values, J = dense_jacobian(group, x)
        assert np.any(values > -1.0)
        assert np.allclose(J, fd_jacobian(group, x), atol=1e-5), group.name


def test_objective_is_the_weighted_sum_of_squared_velocities_and_accelerations():
    problem = doorway_problem()
    s = TrajOptSettings(waypoints=5, velocity_weights=(2.0, 0.5, 1.0, 1.0), acceleration_weights=(3.0, 1.0, 1.0, 1.0))
    tp = TrajOptProblem(problem, s)
    W = np.random.default_rng(0).normal(size=(5, 3))
    wv, wa = np.array([2.0, 2.0, 0.5]), np.array([3.0, 3.0, 1.0])
    expected = np.sum((wv * np.diff(W, axis=0)) ** 2) + np.sum((wa * np.diff(W, 2, axis=0)) ** 2)
    assert 0.5 * W.ravel() @ tp.sqp.P @ W.ravel() == pytest.approx(expected)


def test_start_is_pinned_and_a_joint_goal_bounds_the_last_waypoint_inside_its_tolerance():
    problem = doorway_problem()
    tp = TrajOptProblem(problem, TrajOptSettings(waypoints=6, goal_fraction=0.5))
    n = 3
    assert np.array_equal(tp.lb[:n], problem.q_start) and np.array_equal(tp.ub[:n], problem.q_start)
    last = slice(5 * n, 5 * n + 2)
    assert np.allclose(tp.lb[last], [2.0 - 0.01, 1.5 - 0.01]) and np.allclose(tp.ub[last], [2.0 + 0.01, 1.5 + 0.01])


def test_a_trajectory_through_a_doorway_validates():
    problem = doorway_problem()
    result = TrajOptBackend().solve(problem, doorway_query(), AStarInitialiser())
    assert result.success, result.reason
    check = validate(problem, result.trajectory)
    assert check.success, check.reason
    W = result.trajectory.waypoints
    crossing = np.argmax(W[:, 0] > 0)  # the first waypoint past the wall went through the gap
    assert abs(W[crossing, 1]) < 0.4


def test_same_seed_gives_identical_waypoints():
    a = TrajOptBackend().solve(doorway_problem(), doorway_query(seed=5), AStarInitialiser())
    b = TrajOptBackend().solve(doorway_problem(), doorway_query(seed=5), AStarInitialiser())
    assert np.array_equal(a.trajectory.waypoints, b.trajectory.waypoints)


def test_an_unreachable_goal_is_a_failure_with_a_reason_not_an_exception():
    closed = [*WALLS, ("plug", Box((0.2, 0.8, 1.0)), transform([0.0, 0.0, 0.5]))]  # no doorway
    problem = doorway_problem(static=closed)
    result = TrajOptBackend(retries=2, max_iterations=40).solve(problem, doorway_query(), AStarInitialiser())
    assert not result.success and result.failure is not None
    assert result.reason
    assert result.trajectory is not None and not validate(problem, result.trajectory).success


def test_the_time_budget_ends_planning_with_a_timeout():
    problem = doorway_problem()
    result = TrajOptBackend().solve(problem, doorway_query(budget=0.01), None)  # a line through the wall needs work
    assert not result.success
    assert result.failure is Failure.TIMEOUT and "timeout" in result.reason


def test_astar_initialiser_follows_the_grid_and_notes_a_fallback():
    problem, query = doorway_problem(), doorway_query()
    ini = AStarInitialiser()
    guess = ini.initial_trajectory(problem, query, 20)
    W = guess.waypoints
    assert W.shape == (20, 3) and np.allclose(W[0], problem.q_start) and np.allclose(W[-1], query.q_goal)
    assert problem.scene.grid.is_free(W[:, :2]).all() and guess.fallback == ""
    no_grid = dataclasses.replace(problem, scene=SceneContext())
    guess = ini.initial_trajectory(no_grid, query, 20)
    assert "interpolated" in guess.fallback
    assert np.allclose(guess.waypoints[10], problem.q_start + (query.q_goal - problem.q_start) * 10 / 19)


def test_an_initialiser_of_the_wrong_shape_is_an_error_not_a_silent_fallback():
    class Broken:
        def initial_trajectory(self, problem, query, waypoints):
            return InitialGuess(np.zeros((waypoints - 1, 3)))

    with pytest.raises(ValueError, match="shape"):
        TrajOptBackend().solve(doorway_problem(), doorway_query(), Broken())


def test_trajopt_and_akr_are_registered():
    from smmp.registry import default_registry

    reg = default_registry()
    comp = reg.component("motion_backend", "trajopt")
    assert {"waypoints", "velocity_weights", "collision_slots", "retries"} <= {p.name for p in comp.params}
    assert reg.component("initialiser", "astar")
    choices = reg.method("akr").choices
    assert (choices["initialiser"].name, choices["motion_backend"].name) == ("astar", "trajopt")
    backend = comp.create({"waypoints": 12})
    assert backend.settings.waypoints == 12


def test_a_qpsolvers_backend_plans_the_doorway_too():
    pytest.importorskip("clarabel")
    problem = doorway_problem()
    result = TrajOptBackend(qp_solver="qpsolvers:clarabel").solve(problem, doorway_query(), AStarInitialiser())
    assert result.success, result.reason
    assert validate(problem, result.trajectory).success
