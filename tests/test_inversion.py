"""Forward kinematics (numpy ground truth) and kinematics inversion (Alg. 1) as properties."""

import math

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from smmp.errors import SmmpError
from smmp.kinematics.fk import forward_kinematics, inv, transform
from smmp.kinematics.inversion import invert_tree
from smmp.kinematics.tree import Box, Geometry, Joint, KinematicTree, Link


def chain() -> KinematicTree:
    """base -(rev z at x=1)-> a -(prismatic x, 0.5 up)-> b."""
    t = KinematicTree("chain", "base")
    for n in ("base", "a", "b"):
        t.add_link(Link(n, [Geometry(Box((0.1, 0.1, 0.1)))]))
    t.add_joint(Joint("j1", "revolute", "base", "a", transform([1, 0, 0]), np.array([0, 0, 1.0]), -2, 2))
    t.add_joint(Joint("j2", "prismatic", "a", "b", transform([0, 0, 0.5]), np.array([1.0, 0, 0]), 0, 1))
    return t


def test_fk_matches_a_hand_computed_chain():
    poses = forward_kinematics(chain(), {"j1": math.pi / 2, "j2": 0.3}, root_pose=transform([0, 0, 1]))
    np.testing.assert_allclose(poses["base"][:3, 3], [0, 0, 1])
    np.testing.assert_allclose(poses["a"][:3, 3], [1, 0, 1])
    np.testing.assert_allclose(poses["b"][:3, 3], [1, 0.3, 1.5], atol=1e-12)  # x of a points along world y


def test_fk_puts_absent_joints_at_zero():
    poses = forward_kinematics(chain())
    np.testing.assert_allclose(poses["b"][:3, 3], [1, 0, 0.5])


def test_inversion_keeps_names_limits_and_poses_of_a_chain():
    t = chain()
    q = {"j1": 0.7, "j2": 0.4}
    before = forward_kinematics(t, q)
    it = invert_tree(t, "b")
    assert it.root == "b" and set(it.moving_joints()[i].name for i in range(2)) == {"j1", "j2"}
    assert (it.joints["j1"].lower, it.joints["j1"].upper) == (-2, 2)
    after = forward_kinematics(it, q, root_pose=before["b"])
    for link in t.links:
        np.testing.assert_allclose(after[link], before[link], atol=1e-12)


def test_unknown_new_root_is_a_user_error():
    with pytest.raises(SmmpError, match="link 'nope': no such link"):
        invert_tree(chain(), "nope")


# ---- property tests on random trees ----------------------------------------------------------

def unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


@st.composite
def random_tree(draw):
    """Up to 8 joints, mixed types; origins with and without offsets, axes aligned or not."""
    n = draw(st.integers(1, 8))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    t = KinematicTree("rand", "l0")
    t.add_link(Link("l0", [Geometry(Box((0.1, 0.2, 0.3)))]))
    for i in range(1, n + 1):
        parent = f"l{rng.integers(0, i)}"
        jtype = ("fixed", "revolute", "prismatic")[rng.integers(0, 3)]
        axis = unit(rng) if rng.random() < 0.5 else np.eye(3)[rng.integers(0, 3)] * rng.choice([-1, 1])
        kind = rng.integers(0, 3)  # general origin, pure rotation, offset along the joint axis
        R = transform(rpy=rng.uniform(-math.pi, math.pi, 3))
        xyz = rng.uniform(-1, 1, 3) if kind == 0 else (np.zeros(3) if kind == 1 else R[:3, :3] @ axis * rng.uniform(-1, 1))
        origin = transform(xyz) @ R
        lo = rng.uniform(-2, 0)
        t.add_link(Link(f"l{i}", [Geometry(Box((0.1, 0.1, 0.1)), transform(rng.uniform(-1, 1, 3)))]))
        t.add_joint(Joint(f"j{i}", jtype, parent, f"l{i}", origin, axis, lo, lo + rng.uniform(0, 3), 1.0 + i))
    new_root = f"l{rng.integers(0, n + 1)}"
    q = {j.name: float(rng.uniform(j.lower, j.upper)) for j in t.moving_joints()}
    return t, new_root, q, transform(rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 3))


def max_error(a, b, links):
    return max(np.abs(a[n] - b[n]).max() for n in links)


PROPERTY = settings(max_examples=150, deadline=None)


@seed(20261212)
@PROPERTY
@given(random_tree())
def test_inverted_tree_gives_every_link_the_same_world_pose(case):
    tree, new_root, q, world = case
    before = forward_kinematics(tree, q, root_pose=world)
    inverted = invert_tree(tree, new_root)
    after = forward_kinematics(inverted, q, root_pose=before[new_root])
    assert max_error(before, after, tree.links) < 1e-9
    assert set(tree.links) <= set(inverted.links)
    assert all(not inverted.links[n].geometries for n in set(inverted.links) - set(tree.links))


@seed(20261213)
@PROPERTY
@given(random_tree())
def test_inversion_keeps_joint_names_types_and_limits(case):
    tree, new_root, _, _ = case
    inverted = invert_tree(tree, new_root)
    assert [j.name for j in tree.moving_joints()] == sorted(
        (j.name for j in inverted.moving_joints()), key=list(tree.joints).index)
    for j in tree.moving_joints():
        k = inverted.joints[j.name]
        assert (k.type, k.lower, k.upper, k.velocity) == (j.type, j.lower, j.upper, j.velocity)
        assert math.isclose(np.linalg.norm(k.axis), 1.0)


@seed(20261214)
@PROPERTY
@given(random_tree())
def test_inverted_tree_is_parent_first_and_a_tree(case):
    tree, new_root, _, _ = case
    inverted = invert_tree(tree, new_root)
    seen = {inverted.root}
    for j in inverted.joints.values():
        assert j.parent in seen and j.child not in seen
        seen.add(j.child)
    assert seen == set(inverted.links)


@seed(20261215)
@PROPERTY
@given(random_tree())
def test_inverting_back_restores_poses_and_structure(case):
    tree, new_root, q, world = case
    before = forward_kinematics(tree, q, root_pose=world)
    back = invert_tree(invert_tree(tree, new_root), tree.root)
    after = forward_kinematics(back, q, root_pose=world)
    assert max_error(before, after, tree.links) < 1e-9
    assert set(back.links) == set(tree.links)
    assert {(j.name, j.parent, j.child) for j in back.joints.values()} == {
        (j.name, j.parent, j.child) for j in tree.joints.values()}
    for j in tree.joints.values():
        np.testing.assert_allclose(back.joints[j.name].origin, j.origin, atol=1e-12)
        np.testing.assert_allclose(back.joints[j.name].axis, j.axis, atol=1e-12)
