"""Signed distances, witness points and distance gradients (the optimiser's collision rows)."""

import numpy as np
import pytest

from smmp.kinematics.collision import close_pairs, distance_rows, pair_distances
from smmp.kinematics.compile import compile_tree
from smmp.kinematics.fk import transform
from smmp.kinematics.tree import Box, Capsule, Geometry, Joint, KinematicTree, Link, Sphere

X, Y, Z = np.eye(3)
BOX = ("box", Box((0.4, 0.6, 1.0)), transform([1.2, 0.3, 0.5], [0.2, 0.1, 0.4]))
BALL = ("ball", Sphere(0.15), transform([0.4, -0.45, 0.8]))


def arm() -> KinematicTree:
    """Prismatic x, revolute z, revolute y, revolute (unaligned): capsule links."""
    t = KinematicTree("arm", "world")
    t.add_link(Link("world"))
    t.add_link(Link("slider"))
    t.add_link(Link("l1", [Geometry(Capsule(0.06, 0.4), transform([0, 0, 0.2]))]))
    t.add_link(Link("l2", [Geometry(Capsule(0.05, 0.5), transform([0.25, 0, 0], [0, np.pi / 2, 0]))]))
    t.add_link(Link("l3", [Geometry(Capsule(0.04, 0.3), transform([0.15, 0, 0], [0, np.pi / 2, 0]))]))
    t.add_joint(Joint("x", "prismatic", "world", "slider", transform([0, 0, 0.3]), X, -2, 2))
    t.add_joint(Joint("yaw", "revolute", "slider", "l1", np.eye(4), Z, -3, 3))
    t.add_joint(Joint("pitch", "revolute", "l1", "l2", transform([0, 0, 0.4]), -Y, -3, 3))
    t.add_joint(Joint("elbow", "revolute", "l2", "l3", transform([0.5, 0, 0]), np.array([0, 0.6, 0.8]), -3, 3))
    return t


@pytest.fixture(scope="module")
def model():
    return compile_tree(arm(), static=[BOX, BALL])


def fd_gradient(c, q, pid, eps=1e-6):
    g = np.zeros(c.nq)
    for i in range(c.nq):
        dq = np.zeros(c.nq)
        dq[i] = eps
        g[i] = (pair_distances(c, q + dq, [pid]).distance[0] - pair_distances(c, q - dq, [pid]).distance[0]) / (2 * eps)
    return g


def pair_id(c, a, b):
    return c.pair_names.index((a, b))


def random_configurations(c, n, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(c.lower, c.upper) for _ in range(n)]


@pytest.mark.parametrize("obstacle", ["box", "ball"])
@pytest.mark.parametrize("link", ["l1", "l2", "l3"])
def test_distance_gradient_matches_finite_differences(model, link, obstacle):
    pid = pair_id(model, link, obstacle)
    checked = 0
    for q in random_configurations(model, 60, seed=len(link) * 7 + len(obstacle) + int(link[1])):
        res = pair_distances(model, q, [pid])
        if res.distance[0] > 0.5:
            continue  # keep to the interesting region, including penetration
        d, J, ids = distance_rows(model, q, margin=1.0)
        row = J[list(ids).index(pid)]
        np.testing.assert_allclose(row, fd_gradient(model, q, pid), atol=1e-5)
        checked += 1
    assert checked >= 3


def test_self_collision_gradient_matches_finite_differences(model):
    pid = pair_id(model, "l1", "l3")
    for q in random_configurations(model, 10, seed=3):
        _, J, ids = distance_rows(model, q, margin=10.0)
        np.testing.assert_allclose(J[list(ids).index(pid)], fd_gradient(model, q, pid), atol=1e-5)


def test_penetration_gives_a_negative_signed_distance_with_consistent_normal(model):
    found = False
    for q in random_configurations(model, 400, seed=11):
        res = pair_distances(model, q)
        if (res.distance < -0.01).any():
            found = True
            k = int(np.argmin(res.distance))
            assert res.distance[k] == pytest.approx(res.normal[k] @ (res.p2[k] - res.p1[k]), abs=1e-9)
            assert np.linalg.norm(res.normal[k]) == pytest.approx(1.0)
            break
    assert found


def test_sphere_sphere_penetration_depth_is_exact():
    t = KinematicTree("ball", "world")
    t.add_link(Link("world"))
    t.add_link(Link("b", [Geometry(Sphere(0.2))]))
    t.add_joint(Joint("x", "prismatic", "world", "b", np.eye(4), X, -5, 5))
    c = compile_tree(t, static=[("o", Sphere(0.3), transform([1.0, 0, 0]))])
    res = pair_distances(c, [0.6])
    assert res.distance[0] == pytest.approx(-0.1, abs=1e-9)
    np.testing.assert_allclose(res.normal[0], X, atol=1e-9)
    d, J, _ = distance_rows(c, np.array([0.6]), margin=0.0)
    np.testing.assert_allclose(J, [[-1.0]], atol=1e-9)


def segment_distance(p, a, b):
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    return np.linalg.norm(p - (a + t * (b - a)))


def test_witness_points_lie_on_both_surfaces(model):
    box_pose, half = BOX[2], np.array(BOX[1].size) / 2
    for q in random_configurations(model, 30, seed=5):
        res = pair_distances(model, q)
        poses = model.link_poses(q)
        for k, (a, b) in enumerate(model.pair_names):
            if a != "l2" or b not in ("box", "ball"):
                continue
            # l2's capsule: axis along the link's x from 0 to 0.5
            P = poses["l2"]
            s0, s1 = P[:3, 3], P[:3, 3] + 0.5 * P[:3, 0]
            assert segment_distance(res.p1[k], s0, s1) == pytest.approx(0.05, abs=1e-6)
            if b == "ball":
                assert np.linalg.norm(res.p2[k] - BALL[2][:3, 3]) == pytest.approx(0.15, abs=1e-6)
            else:
                local = (np.linalg.inv(box_pose) @ np.append(res.p2[k], 1))[:3]
                assert np.all(np.abs(local) <= half + 1e-6)
                assert np.max(np.abs(local) - half) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("margin", [-0.02, 0.0, 0.05, 0.3, 2.0])
def test_distance_rows_returns_exactly_the_pairs_below_the_margin(model, margin):
    for q in random_configurations(model, 25, seed=int(margin * 100) + 50):
        full = pair_distances(model, q)
        d, J, ids = distance_rows(model, q, margin)
        assert set(ids.tolist()) == set(np.nonzero(full.distance < margin)[0].tolist())
        np.testing.assert_allclose(d, full.distance[ids], atol=1e-12)
        assert J.shape == (len(ids), model.nq)


def test_no_close_pairs_gives_empty_rows(model):
    far = np.array([-2.0, 3.0, 0.0, 0.0])
    d, J, ids = distance_rows(model, far, margin=0.01)
    assert d.shape == (0,) and J.shape == (0, model.nq) and ids.shape == (0,)
    assert len(close_pairs(model, far, 0.01).pair_ids) == 0


def test_collision_checks_after_distance_rows_still_see_every_pair(model):
    for q in random_configurations(model, 30, seed=9):
        distance_rows(model, q, margin=-1.0)  # no candidates
        distance_rows(model, q, margin=0.01)  # a few candidates
        full = pair_distances(model, q)
        assert model.in_collision(q, margin=0.05) == bool((full.distance < 0.05).any())


def test_many_configurations_at_once_equal_one_at_a_time(model):
    """The batched query (the optimiser's collision rows) returns what single queries do,
    also when the same pair is close at several configurations."""
    from smmp.kinematics.collision import distance_rows_many

    Q = np.array(random_configurations(model, 40, seed=21))
    Q[20:] = Q[:20] + 1e-3  # pairs repeat across configurations
    d, J, ids, rows = distance_rows_many(model, Q, 0.3)
    assert np.all(np.diff(rows) >= 0)
    for i, q in enumerate(Q):
        d1, J1, ids1 = distance_rows(model, q, 0.3)
        sel = rows == i
        np.testing.assert_array_equal(ids[sel], ids1)
        np.testing.assert_allclose(d[sel], d1, atol=1e-9)
        np.testing.assert_allclose(J[sel], J1, atol=1e-9)


def test_a_query_among_some_pairs_returns_exactly_those_of_the_full_query(model):
    """``among`` (one mask for all configurations, or one per configuration) restricts the
    answer to those pairs and changes nothing else."""
    from smmp.kinematics.collision import distance_rows_many

    Q = np.array(random_configurations(model, 30, seed=5))
    rng = np.random.default_rng(0)
    d, J, ids, rows = distance_rows_many(model, Q, 0.3)
    for among in (rng.random(len(model.pair_names)) < 0.5, rng.random((len(Q), len(model.pair_names))) < 0.5):
        ds, Js, idss, rowss = distance_rows_many(model, Q, 0.3, among)
        keep = among[ids] if among.ndim == 1 else among[rows, ids]
        np.testing.assert_array_equal(idss, ids[keep])
        np.testing.assert_array_equal(rowss, rows[keep])
        np.testing.assert_allclose(ds, d[keep], atol=1e-12)
        np.testing.assert_allclose(Js, J[keep], atol=1e-12)


def shapes_tree() -> KinematicTree:
    """One moving link of every shape kind (box, cylinder, capsule, sphere) on an arm."""
    from smmp.kinematics.tree import Cylinder

    t = KinematicTree("shapes", "world")
    t.add_link(Link("world"))
    t.add_link(Link("slider", [Geometry(Box((0.9, 0.5, 0.3)), transform([0, 0, 0.15], [0, 0, 0.3]))]))
    t.add_link(Link("l1", [Geometry(Cylinder(0.05, 0.6), transform([0, 0, 0.3]))]))
    t.add_link(Link("l2", [Geometry(Capsule(0.04, 0.7), transform([0.35, 0, 0], [0, np.pi / 2, 0])),
                           Geometry(Sphere(0.08), transform([0.7, 0, 0]))]))
    t.add_joint(Joint("x", "prismatic", "world", "slider", transform([0, 0, 0.1]), X, -2, 2))
    t.add_joint(Joint("yaw", "revolute", "slider", "l1", transform([0.2, 0, 0.3]), Z, -3, 3))
    t.add_joint(Joint("pitch", "revolute", "l1", "l2", transform([0, 0, 0.6]), -Y, -3, 3))
    return t


def test_the_broad_phase_never_bounds_a_pair_above_its_distance():
    """The broad phase's bounds are lower bounds of coal's separation, for every shape
    kind, static and self pairs, at many configurations at once."""
    from smmp.kinematics.collision import _broadphase

    c = compile_tree(shapes_tree(), static=[BOX, BALL])
    bp = _broadphase(c)
    Q = np.array(random_configurations(c, 200, seed=8))
    lb = bp.lower_bounds(bp.poses(c, Q))
    exact = np.array([pair_distances(c, q).distance for q in Q])
    assert np.all(lb <= np.maximum(exact, 0.0) + 1e-9)  # bounds of the separation, not of a depth
    for margin in (-0.05, 0.0, 0.05, 0.3):
        for q in Q[:40]:
            d, _, ids = distance_rows(c, q, margin)
            assert set(ids.tolist()) == set(np.nonzero(pair_distances(c, q).distance < margin)[0].tolist())


def test_batched_collision_tests_agree_with_exact_distances(model):
    """``in_collision_many`` (one broad-phase call for many configurations) says "in
    collision" exactly where some pair's signed distance is below zero."""
    Q = np.array(random_configurations(model, 200, seed=11))
    truth = np.array([bool((pair_distances(model, q).distance < 0).any()) for q in Q])
    assert 0 < truth.sum() < len(Q)  # both outcomes are exercised
    np.testing.assert_array_equal(model.in_collision_many(Q), truth)
