"""Compiling trees to pinocchio + coal: same kinematics as the tree, the right pairs and shapes."""

from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, seed, settings

from smmp.errors import SmmpError
from smmp.kinematics.compile import compile_tree
from smmp.kinematics.fk import forward_kinematics, transform
from smmp.kinematics.inversion import invert_tree
from smmp.kinematics.tree import Box, Capsule, Cylinder, Geometry, Joint, KinematicTree, Link, Mesh, Sphere
from tests.test_inversion import random_tree

CUBE = Path(__file__).parent / "data" / "urdf" / "cube.stl"
Z = np.array([0, 0, 1.0])


def arm() -> KinematicTree:
    """base -rz-> l1 -(-y)-> l2 -fixed-> tool (no geometry) -px-> finger; plus a side link on base."""
    t = KinematicTree("arm", "base")
    t.add_link(Link("base", [Geometry(Box((0.5, 0.5, 0.2)))]))
    t.add_link(Link("l1", [Geometry(Capsule(0.05, 0.3), transform([0, 0, 0.15]))]))
    t.add_link(Link("l2", [Geometry(Capsule(0.05, 0.4), transform([0.2, 0, 0], [0, np.pi / 2, 0]))]))
    t.add_link(Link("tool"))
    t.add_link(Link("finger", [Geometry(Sphere(0.03))]))
    t.add_link(Link("mast", [Geometry(Cylinder(0.05, 1.0), transform([0, 0, 0.5]))]))
    t.add_joint(Joint("j1", "revolute", "base", "l1", transform([0, 0, 0.1]), Z, -3, 3, 2.0))
    t.add_joint(Joint("j2", "revolute", "l1", "l2", transform([0, 0, 0.3]), np.array([0, -1.0, 0]), -2, 2, 2.0))
    t.add_joint(Joint("tool_fix", "fixed", "l2", "tool", transform([0.4, 0, 0])))
    t.add_joint(Joint("j3", "prismatic", "tool", "finger", np.eye(4), np.array([1.0, 0, 0]), 0, 0.1, 0.5))
    t.add_joint(Joint("mast_fix", "fixed", "base", "mast", transform([-0.2, 0, 0.1])))
    return t


def test_q_order_and_limits_follow_the_moving_joints_of_the_tree():
    c = compile_tree(arm())
    assert c.joint_names == ["j1", "j2", "j3"] and c.nq == 3
    np.testing.assert_array_equal(c.lower, [-3, -2, 0])
    np.testing.assert_array_equal(c.upper, [3, 2, 0.1])
    np.testing.assert_array_equal(c.velocity, [2, 2, 0.5])
    np.testing.assert_array_equal(c.neutral(), [0, 0, 0])
    np.testing.assert_array_equal(c.clip([5, -5, 0.5]), [3, -2, 0.1])
    assert [c.model.joints[i].shortname() for i in range(1, 4)] == ["JointModelRZ", "JointModelRY", "JointModelPX"]


def test_every_link_has_a_frame_and_fixed_joints_are_not_pinocchio_joints():
    c = compile_tree(arm())
    assert c.model.njoints == 4  # universe + 3 moving joints
    assert set(c.link_frame) == set(arm().links)
    assert c.link_joint["tool"] == c.link_joint["l2"] and c.link_joint["mast"] == 0


@seed(7)
@settings(max_examples=60, deadline=None)
@given(random_tree())
def test_link_poses_equal_numpy_fk_also_for_inverted_trees(case):
    tree, new_root, q, world = case
    for t, root_pose in ((tree, world), (invert_tree(tree, new_root), None)):
        if root_pose is None:
            root_pose = forward_kinematics(tree, q, world)[new_root]
        c = compile_tree(t, root_pose=root_pose)
        qv = np.array([q[n] for n in c.joint_names])
        truth = forward_kinematics(t, q, root_pose)
        poses = c.link_poses(qv)
        assert max(np.abs(poses[n] - truth[n]).max() for n in t.links) < 1e-9
        np.testing.assert_allclose(c.link_pose(qv, new_root), truth[new_root], atol=1e-9)


@seed(8)
@settings(max_examples=30, deadline=None)
@given(random_tree())
def test_q_order_is_insertion_order_and_jacobians_are_right_on_random_trees(case):
    tree, _, q, world = case
    c = compile_tree(tree, root_pose=world)
    assert c.joint_names == [j.name for j in tree.moving_joints()]
    qv = np.array([q[n] for n in c.joint_names])
    for link in tree.links:
        J = c.frame_jacobian(qv, link)
        for i in range(c.nq):
            dq = np.zeros(c.nq)
            dq[i] = 1e-6
            dp = (c.link_pose(qv + dq, link)[:3, 3] - c.link_pose(qv - dq, link)[:3, 3]) / 2e-6
            np.testing.assert_allclose(J[:3, i], dp, atol=1e-6)


def test_a_tree_listed_child_first_is_compiled_depth_first():
    t = arm()
    shuffled = KinematicTree(t.name, t.root, dict(t.links))
    for name in ["j3", "j2", "tool_fix", "j1", "mast_fix"]:
        shuffled.add_joint(t.joints[name])
    c = compile_tree(shuffled)
    assert c.joint_names == ["j1", "j2", "j3"]


def test_frame_jacobian_matches_finite_differences():
    c = compile_tree(arm())
    q = np.array([0.3, -0.7, 0.05])
    J = c.frame_jacobian(q, "finger")
    eps = 1e-6
    for i in range(c.nq):
        dq = np.zeros(c.nq)
        dq[i] = eps
        p, m = c.link_pose(q + dq, "finger"), c.link_pose(q - dq, "finger")
        np.testing.assert_allclose(J[:3, i], (p[:3, 3] - m[:3, 3]) / (2 * eps), atol=1e-7)
        dR = (p[:3, :3] - m[:3, :3]) / (2 * eps) @ c.link_pose(q, "finger")[:3, :3].T
        np.testing.assert_allclose(J[3:, i], [dR[2, 1], dR[0, 2], dR[1, 0]], atol=1e-7)


def test_self_pairs_skip_rigid_and_adjacent_links_seeing_through_empty_frames():
    c = compile_tree(arm())
    pairs = {frozenset(p) for p in c.pair_names}
    # base-l1, l1-l2 adjacent; l2-finger adjacent through the geometry-less tool frame;
    # base-mast rigid. Left: base-l2, base-finger, l1-finger, l1-mast, l2-mast, finger-mast.
    expected = {frozenset(p) for p in [("base", "l2"), ("base", "finger"), ("l1", "finger"),
                                       ("l1", "mast"), ("l2", "mast"), ("finger", "mast")]}
    assert pairs == expected
    assert compile_tree(arm(), self_collision=False).pair_names == []


def test_static_obstacles_pair_with_moving_links_only_and_pairs_can_be_disabled():
    wall = ("wall", Box((0.1, 4, 2)), transform([2, 0, 1]))
    c = compile_tree(arm(), static=[wall], disabled_pairs=[("l1", "finger"), ("wall", "finger")])
    pairs = {frozenset(p) for p in c.pair_names}
    assert {frozenset(("wall", n)) for n in ("l1", "l2")} <= pairs
    assert not {frozenset(("wall", n)) for n in ("base", "mast", "finger")} & pairs  # fixed to world / disabled
    assert frozenset(("l1", "finger")) not in pairs
    with pytest.raises(SmmpError, match="no link or obstacle 'ghost'"):
        compile_tree(arm(), static=[wall], disabled_pairs=[("ghost", "l1")])
    with pytest.raises(SmmpError, match="'l1': name already used"):
        compile_tree(arm(), static=[("l1", Sphere(1.0), np.eye(4))])


def one_link(shape, origin=np.eye(4)) -> KinematicTree:
    t = KinematicTree("one", "world")
    t.add_link(Link("world"))
    t.add_link(Link("body", [Geometry(shape, origin)]))
    t.add_joint(Joint("x", "prismatic", "world", "body", np.eye(4), np.array([1.0, 0, 0]), -5, 5))
    return t


def distance(c, q) -> float:
    pin.computeDistances(c.model, c.data, c.geom_model, c.geom_data, np.asarray(q, dtype=float))
    return c.geom_data.distanceResults[0].min_distance


@pytest.mark.parametrize("shape, extent", [
    (Capsule(0.1, 1.0), 0.6),  # segment length 1 along z: the tip is at 0.5 + 0.1
    (Cylinder(0.1, 1.0), 0.5),  # full length 1 along z
    (Box((0.2, 0.2, 1.0)), 0.5),  # full side lengths
    (Sphere(0.6), 0.6),
    (Mesh(CUBE, (1.0, 1.0, 1.0)), 0.5),  # unit cube mesh -> convex hull
    (Mesh(CUBE, (1.0, 1.0, 2.0)), 1.0),  # scaled
])
def test_shapes_have_the_documented_size_along_z(shape, extent):
    probe = ("probe", Sphere(0.1), transform([0, 0, 2.0]))
    c = compile_tree(one_link(shape), static=[probe])
    assert distance(c, [0.0]) == pytest.approx(2.0 - 0.1 - extent, abs=1e-6)


def test_meshes_become_convex_hulls():
    c = compile_tree(one_link(Mesh(CUBE)))
    assert isinstance(c.geom_model.geometryObjects[0].geometry, coal.ConvexBase)


def test_in_collision_respects_the_margin():
    probe = ("probe", Sphere(0.1), transform([1.0, 0, 0]))
    c = compile_tree(one_link(Sphere(0.1)), static=[probe])
    assert c.in_collision([0.85])  # penetrating by 0.05
    assert not c.in_collision([0.7])  # 0.1 apart
    assert c.in_collision([0.7], margin=0.15)
    assert not c.in_collision([0.7], margin=0.05)
    assert c.colliding_pairs([0.85]) == [("body", "probe")]
