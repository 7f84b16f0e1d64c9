"""Robot models: the UR5e from its DH parameters, limits, collision geometry, tucked pose."""

import math

import numpy as np
import pytest

from .collision_util import distance, min_self_distance, world_geometries
from smmp.errors import SmmpError
from smmp.kinematics.fk import forward_kinematics
from smmp.kinematics.se3 import inv
from smmp.kinematics.tree import Box, Capsule, Mesh
from smmp.robot import UR5E_DH, aerial_manipulator, mobile_ur5e, robot_by_name


@pytest.fixture(scope="module")
def ur5e():
    return mobile_ur5e()


def dh_product(q):
    """Standard DH, written out independently: prod Rz(q) Tz(d) Tx(a) Rx(alpha)."""
    T = np.eye(4)
    for qi, d, a, al in zip(q, UR5E_DH["d"], UR5E_DH["a"], UR5E_DH["alpha"]):
        c, s, ca, sa = math.cos(qi), math.sin(qi), math.cos(al), math.sin(al)
        T = T @ np.array([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s], [0, sa, ca, d], [0, 0, 0, 1]])
    return T


def test_tool0_at_the_neutral_pose_matches_the_published_dh_check(ur5e):
    poses = forward_kinematics(ur5e.tree, {}, ur5e.base_pose())
    offset = (inv(poses["arm_base_link"]) @ poses["tool0"])[:3, 3]
    np.testing.assert_allclose(offset, [-0.8172, -0.2329, 0.0628], atol=1e-9)


def test_tree_equals_the_dh_product_for_random_joint_values(ur5e):
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(-math.pi, math.pi, 6)
        poses = forward_kinematics(ur5e.tree, dict(zip(ur5e.arm_joints, q)))
        np.testing.assert_allclose(inv(poses["arm_base_link"]) @ poses["tool0"], dh_product(q), atol=1e-12)


def test_arm_joints_limits_and_velocities_follow_reference(ur5e):
    assert ur5e.arm_joints == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                               "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    for name in ur5e.arm_joints:
        j = ur5e.tree.joints[name]
        assert j.type == "revolute"
        assert (j.lower, j.upper) == (-math.pi, math.pi)
        assert j.velocity == ur5e.velocity[name] == 3.14
    assert [j.name for j in ur5e.tree.moving_joints()] == ur5e.arm_joints
    assert ur5e.base == "planar" and ur5e.base_joints == ("base_x", "base_y", "base_yaw")
    assert ur5e.base_limits == {"base_x": (-10.0, 10.0), "base_y": (-10.0, 10.0), "base_yaw": (-math.pi, math.pi)}
    assert all(ur5e.velocity[b] == 5.0 for b in ur5e.base_joints)


def test_base_frame_height_footprint_and_mount(ur5e):
    assert ur5e.base_link == ur5e.tree.root == "base_link"
    assert ur5e.base_height == 0.145
    T = ur5e.base_pose({"base_x": 1.0, "base_y": 2.0, "base_yaw": 0.5})
    np.testing.assert_allclose(T[:3, 3], [1.0, 2.0, 0.145])
    (g,) = ur5e.tree.links["base_link"].geometries
    assert g.shape.size == (0.99, 0.67, 0.39)
    world = ur5e.base_pose() @ g.origin
    assert world[2, 3] - 0.39 / 2 == pytest.approx(0.0)  # the base box stands on the floor
    assert ur5e.footprint == (0.495, 0.335)
    mount = forward_kinematics(ur5e.tree, {}, ur5e.base_pose())["arm_base_link"]
    np.testing.assert_allclose(mount[:3, 3], [0.0, 0.0, 0.39])  # on top, at the rotation centre
    with pytest.raises(SmmpError, match="unknown base joint"):
        ur5e.base_pose({"base_z": 1.0})


def test_collision_geometry_is_capsules_for_the_arm_and_boxes_elsewhere(ur5e):
    for name, link in ur5e.tree.links.items():
        for g in link.geometries:
            assert not isinstance(g.shape, Mesh)
            if name.endswith(("shoulder_link", "arm_link", "forearm_link")) or name.startswith("wrist"):
                assert isinstance(g.shape, Capsule), name
            else:
                assert isinstance(g.shape, Box), name
    assert all(ur5e.tree.links[n].geometries for n in
               ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"))


def test_tcp_sits_between_the_fingers_on_the_approach_axis(ur5e):
    poses = forward_kinematics(ur5e.tree, {})
    tcp_in_gripper = inv(poses["gripper_link"]) @ poses[ur5e.ee_link]
    np.testing.assert_allclose(tcp_in_gripper[:3, :3], np.eye(3), atol=1e-12)
    fingers = {g.name: g.origin[:3, 3] for g in ur5e.tree.links["gripper_link"].geometries if "finger" in g.name}
    left, right = fingers["finger_left"], fingers["finger_right"]
    p = tcp_in_gripper[:3, 3]
    assert p[0] == pytest.approx(0.0) and p[1] == pytest.approx((left[1] + right[1]) / 2)
    half = {g.name: g.shape.size[2] / 2 for g in ur5e.tree.links["gripper_link"].geometries}
    assert left[2] - half["finger_left"] < p[2] < left[2] + half["finger_left"]  # within the finger length
    inner_gap = abs(left[1] - right[1]) - 0.012
    assert inner_gap == pytest.approx(0.085)  # 2F-85 stroke


def test_home_pose_is_tucked_inside_the_footprint_without_self_collision(ur5e):
    assert set(ur5e.home) == set(ur5e.arm_joints)
    for name, v in ur5e.home.items():
        j = ur5e.tree.joints[name]
        assert j.lower <= v <= j.upper
    poses = forward_kinematics(ur5e.tree, ur5e.home, ur5e.base_pose())
    d, pair = min_self_distance(ur5e.tree, poses)
    assert d > 0.01, pair
    hx, hy = ur5e.footprint
    for link, g, T in world_geometries(ur5e.tree, poses):
        if link == "base_link":
            continue
        r = g.shape.radius if isinstance(g.shape, Capsule) else 0.0
        ext = g.shape.length / 2 if isinstance(g.shape, Capsule) else np.linalg.norm(g.shape.size) / 2
        c = T[:3, 3]
        ends = [c + s * ext * T[:3, 2] for s in (-1, 1)] if isinstance(g.shape, Capsule) else [c]
        for e in ends:
            assert abs(e[0]) + r <= hx + 1e-9 and abs(e[1]) + r <= hy + 1e-9, (link, g.name)
    assert poses[ur5e.ee_link][2, 3] > 0.39 + 0.05  # tcp above the base top


def test_neutral_pose_has_no_self_collision(ur5e):
    d, pair = min_self_distance(ur5e.tree, forward_kinematics(ur5e.tree, {}, ur5e.base_pose()))
    assert d > 0.01, pair


def test_aerial_manipulator_is_a_floating_body_with_a_three_dof_arm():
    r = aerial_manipulator()
    assert r.base == "floating" and len(r.base_joints) == 6
    assert r.arm_joints == [j.name for j in r.tree.moving_joints()] and len(r.arm_joints) == 3
    assert all(r.tree.joints[j].type == "revolute" for j in r.arm_joints)
    body = r.tree.links[r.base_link].geometries
    assert body and all(isinstance(g.shape, Box) for g in body)
    assert max(max(g.shape.size[:2]) for g in body) <= 0.6
    assert all(isinstance(g.shape, Capsule) for n in ("arm_link_1", "arm_link_2") for g in r.tree.links[n].geometries)
    assert r.ee_link in r.tree.links
    T = r.base_pose({"base_x": 1.0, "base_z": 0.5, "base_yaw": 1.0})
    np.testing.assert_allclose(T[:3, 3], [1.0, 0.0, r.base_height + 0.5])
    for q in ({}, r.home):
        d, pair = min_self_distance(r.tree, forward_kinematics(r.tree, q, r.base_pose()))
        assert d > 0.01, pair


def test_robot_by_name_builds_fresh_models_and_lists_the_allowed_names():
    a, b = robot_by_name("mobile_ur5e"), robot_by_name("mobile_ur5e")
    assert a is not b and a.tree is not b.tree
    assert robot_by_name("aerial_manipulator").name == "aerial_manipulator"
    with pytest.raises(SmmpError) as info:
        robot_by_name("pr2", where="x.toml: robot")
    msg = str(info.value)
    assert msg == "x.toml: robot: unknown robot 'pr2'; allowed: mobile_ur5e, aerial_manipulator"


@pytest.mark.parametrize("make", [mobile_ur5e, aerial_manipulator])
def test_self_collision_exempt_pairs_never_collide(make):
    """The exempt pairs are kept apart by the kinematics: positive distance everywhere."""
    import numpy as np

    from smmp.kinematics.akr import build_akr
    from smmp.kinematics.collision import pair_distances

    robot = make()
    akr = build_akr(robot.tree, robot.ee_link)  # every pair checked
    c = akr.compiled
    exempt = {frozenset(p) for p in robot.self_collision_exempt}
    ids = [k for k, names in enumerate(c.pair_names) if frozenset(names) in exempt]
    assert {frozenset(c.pair_names[k]) for k in ids} == exempt
    rng = np.random.default_rng(7)
    for _ in range(500):
        q = np.zeros(c.nq)
        q[akr.arm_dofs] = rng.uniform(-np.pi, np.pi, len(akr.arm_dofs))
        assert pair_distances(c, q, ids).distance.min() > 0.005
