"""The AKR: virtual base + robot + attachment + inverted object, and the chain constraint."""

import numpy as np
import pytest

from smmp.errors import SmmpError
from smmp.kinematics.akr import AKR, GraspedObject, build_akr
from smmp.kinematics.fk import forward_kinematics, inv, transform
from smmp.kinematics.tree import Box, Capsule, Cylinder, Geometry, Joint, KinematicTree, Link, Sphere

X, Y, Z = np.eye(3)
WALL = ("wall", Box((0.1, 4.0, 2.0)), transform([5.2, 0, 1.0]))


def synthetic_arm() -> KinematicTree:
    """A 5-DoF arm on a box base; tool0 is a geometry-less frame, the gripper a box on it."""
    t = KinematicTree("arm", "base_link")
    t.add_link(Link("base_link", [Geometry(Box((0.8, 0.6, 0.3)), transform([0, 0, 0.15]))]))
    t.add_link(Link("shoulder", [Geometry(Capsule(0.06, 0.2), transform([0, 0, 0.1]))]))
    t.add_link(Link("upper", [Geometry(Capsule(0.05, 0.5), transform([0.25, 0, 0], [0, np.pi / 2, 0]))]))
    t.add_link(Link("fore", [Geometry(Capsule(0.04, 0.4), transform([0.2, 0, 0], [0, np.pi / 2, 0]))]))
    t.add_link(Link("wrist", [Geometry(Sphere(0.05))]))
    t.add_link(Link("flange", [Geometry(Capsule(0.03, 0.05), transform([0.025, 0, 0], [0, np.pi / 2, 0]))]))
    t.add_link(Link("tool0"))
    t.add_link(Link("gripper", [Geometry(Box((0.06, 0.12, 0.04)))]))
    t.add_joint(Joint("j1", "revolute", "base_link", "shoulder", transform([0.2, 0, 0.45]), Z, -np.pi, np.pi, 3.14))
    t.add_joint(Joint("j2", "revolute", "shoulder", "upper", transform([0, 0, 0.2]), -Y, -np.pi, np.pi, 3.14))
    t.add_joint(Joint("j3", "revolute", "upper", "fore", transform([0.5, 0, 0]), Y, -np.pi, np.pi, 3.14))
    t.add_joint(Joint("j4", "revolute", "fore", "wrist", transform([0.4, 0, 0]), X, -np.pi, np.pi, 3.14))
    t.add_joint(Joint("j5", "revolute", "wrist", "flange", np.eye(4), np.array([0, 0.6, 0.8]), -np.pi, np.pi, 3.14))
    t.add_joint(Joint("tool_fix", "fixed", "flange", "tool0", transform([0.05, 0, 0])))
    t.add_joint(Joint("grip_fix", "fixed", "tool0", "gripper", transform([0.02, 0, 0])))
    return t


def door() -> KinematicTree:
    """frame -hinge-> panel -latch-> handle; side branches: a frozen flap and a fixed sign."""
    t = KinematicTree("door", "frame")
    t.add_link(Link("frame", [Geometry(Box((0.1, 0.1, 2.0)), transform([0, 0, 1.0]))]))
    t.add_link(Link("panel", [Geometry(Box((0.04, 1.0, 2.0)), transform([0, -0.55, 1.0]))]))
    t.add_link(Link("handle", [Geometry(Cylinder(0.013, 0.1), transform([0, 0, 0], [np.pi / 2, 0, 0]))]))
    t.add_link(Link("flap", [Geometry(Box((0.02, 0.3, 0.1)))]))
    t.add_link(Link("sign", [Geometry(Box((0.01, 0.2, 0.2)))]))
    t.add_joint(Joint("hinge", "revolute", "frame", "panel", transform([5.0, 0.55, 0], [0, 0, np.pi]), Z,
                      -np.pi / 2, np.pi / 2, 1.0))
    t.add_joint(Joint("latch", "revolute", "panel", "handle", transform([-0.08, -0.95, 0.95]), X, -0.6, 0.2, 1.0))
    t.add_joint(Joint("flap_hinge", "revolute", "panel", "flap", transform([0.03, -0.5, 0.1]), Y, -1, 1, 1.0))
    t.add_joint(Joint("sign_fix", "fixed", "frame", "sign", transform([0.1, 0, 1.5])))
    return t


DOOR_ROOT = transform([0.0, 0.0, 0.0])


def base_pose_planar(base):
    return transform([base[0], base[1], 0], [0, 0, base[2]])


def grasp(robot, ee, base_q, arm_q, obj_tree, root_pose, values, link, constraint="fixed", base="planar"):
    """A GraspedObject whose attachment matches the robot configuration (h_chain = 0 there)."""
    free = build_akr(robot, ee, base=base)
    q = free.q_from(base_q, arm_q)
    ee_pose = free.compiled.link_pose(q, ee)
    link_pose = forward_kinematics(obj_tree, values, root_pose)[link]
    return GraspedObject(obj_tree, root_pose, dict(values), link, inv(ee_pose) @ link_pose, constraint)


@pytest.fixture(scope="module")
def door_akr() -> tuple[AKR, np.ndarray]:
    base_q, arm_q = np.array([3.9, -0.5, 0.2]), np.array([0.1, 0.3, -0.6, 0.2, 0.4])
    values = {"hinge": 0.3, "latch": -0.1, "flap_hinge": 0.5}
    obj = grasp(synthetic_arm(), "tool0", base_q, arm_q, door(), DOOR_ROOT, values, "handle")
    akr = build_akr(synthetic_arm(), "tool0", obj=obj, static=[WALL])
    return akr, akr.q_from(base_q, arm_q)


def test_q_order_is_base_arm_then_object_path_joints(door_akr):
    akr, _ = door_akr
    assert akr.joint_names == ["base_x", "base_y", "base_yaw", "j1", "j2", "j3", "j4", "j5", "latch", "hinge"]
    assert akr.base_dofs.tolist() == [0, 1, 2] and akr.arm_dofs.tolist() == [3, 4, 5, 6, 7]
    assert akr.object_joint_names == ["latch", "hinge"] and akr.object_dofs.tolist() == [8, 9]
    assert akr.frozen_object_values == {"flap_hinge": 0.5}
    assert akr.tree.joints["flap_hinge"].type == "fixed"


def test_limits_of_base_and_object_joints(door_akr):
    akr, _ = door_akr
    c = akr.compiled
    np.testing.assert_allclose(c.lower[:3], [-10, -10, -np.pi])
    np.testing.assert_allclose(c.upper[:3], [10, 10, np.pi])
    np.testing.assert_allclose(c.velocity[:3], 5)
    for name, joint in door().joints.items():
        if name in akr.object_joint_names:
            i = akr.joint_names.index(name)
            assert (c.lower[i], c.upper[i], c.velocity[i]) == (joint.lower, joint.upper, joint.velocity)


def test_chain_residual_is_zero_at_the_grasp_configuration(door_akr):
    akr, q = door_akr
    assert akr.chain_dim == 6
    np.testing.assert_allclose(akr.chain_residual(q), 0, atol=1e-10)


def test_object_links_keep_their_world_poses_at_the_grasp_configuration(door_akr):
    akr, q = door_akr
    poses = akr.compiled.link_poses(q)
    truth = forward_kinematics(door(), akr.obj.joint_values, DOOR_ROOT)
    for link in door().links:
        np.testing.assert_allclose(poses[link], truth[link], atol=1e-9)


def test_object_links_relative_to_the_grasped_link_match_the_object_fk_for_any_values(door_akr):
    akr, _ = door_akr
    rng = np.random.default_rng(1)
    c = akr.compiled
    for _ in range(20):
        q = rng.uniform(np.maximum(c.lower, -3), np.minimum(c.upper, 3))
        poses = c.link_poses(q)
        values = akr.object_values(q)
        truth = forward_kinematics(door(), values, DOOR_ROOT)
        for link in door().links:
            np.testing.assert_allclose(inv(poses["handle"]) @ poses[link], inv(truth["handle"]) @ truth[link],
                                       atol=1e-9)


def fd_jacobian(f, q, eps=1e-6):
    return np.column_stack([(f(q + e) - f(q - e)) / (2 * eps) for e in np.eye(len(q)) * eps])


@pytest.mark.parametrize("constraint", ["fixed", "planar"])
def test_chain_jacobian_matches_finite_differences(constraint):
    base_q, arm_q = np.array([3.9, -0.5, 0.2]), np.array([0.1, 0.3, -0.6, 0.2, 0.4])
    obj = grasp(synthetic_arm(), "tool0", base_q, arm_q, door(), transform([0.1, 0.2, 0.3], [0.1, -0.2, 0.5]),
                {"hinge": 0.3}, "handle", constraint)
    akr = build_akr(synthetic_arm(), "tool0", obj=obj)
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = akr.q_from(base_q, arm_q) + rng.normal(scale=0.3, size=akr.nq)
        J = akr.chain_jacobian(q)
        assert J.shape == (akr.chain_dim, akr.nq)
        np.testing.assert_allclose(J, fd_jacobian(akr.chain_residual, q), atol=1e-6)
    # many configurations at once: each row as if asked alone
    Q = akr.q_from(base_q, arm_q) + rng.normal(scale=0.3, size=(7, akr.nq))
    R_many, J_many = akr.chain_terms_many(Q)
    for q, r, Jq in zip(Q, R_many, J_many):
        np.testing.assert_allclose(r, akr.chain_residual(q), atol=1e-12)
        np.testing.assert_allclose(Jq, fd_jacobian(akr.chain_residual, q), atol=1e-6)


def chair() -> KinematicTree:
    t = KinematicTree("chair", "seat")
    t.add_link(Link("seat", [Geometry(Box((0.5, 0.5, 0.05)))]))
    t.add_link(Link("back", [Geometry(Box((0.05, 0.5, 0.5)), transform([0, 0, 0.25]))]))
    t.add_joint(Joint("back_fix", "fixed", "seat", "back", transform([-0.25, 0, 0.05])))
    return t


def test_planar_constraint_allows_base_motion_and_forbids_tilting():
    base_q, arm_q = np.array([1.0, 2.0, 0.3]), np.array([0.0, 0.4, -0.8, 0.0, 0.0])
    chair_pose = transform([1.9, 2.3, 0.45], [0, 0, 0.7])
    obj = grasp(synthetic_arm(), "tool0", base_q, arm_q, chair(), chair_pose, {}, "back", "planar")
    akr = build_akr(synthetic_arm(), "tool0", obj=obj)
    assert akr.chain_dim == 3 and akr.object_joint_names == []
    q = akr.q_from(base_q, arm_q)
    np.testing.assert_allclose(akr.chain_residual(q), 0, atol=1e-10)
    pushed = q.copy()
    pushed[akr.base_dofs] += [0.5, -0.3, 0.8]  # slide and turn on the floor
    np.testing.assert_allclose(akr.chain_residual(pushed), 0, atol=1e-10)
    tilted = q.copy()
    tilted[akr.arm_dofs[1]] += 0.2
    assert np.abs(akr.chain_residual(tilted)).max() > 1e-3


def test_floating_root_adds_no_constraint():
    obj = grasp(synthetic_arm(), "tool0", [0, 0, 0], np.zeros(5), chair(), transform([1.0, 0, 0.5]), {}, "seat",
                "floating")
    akr = build_akr(synthetic_arm(), "tool0", obj=obj)
    q = akr.q_from([0, 0, 0], np.ones(5))
    assert akr.chain_residual(q).shape == (0,) and akr.chain_jacobian(q).shape == (0, akr.nq)


def test_floating_base_has_six_dofs_in_x_y_z_yaw_pitch_roll_order():
    akr = build_akr(synthetic_arm(), "tool0", base="floating")
    assert akr.base_joint_names == ["base_x", "base_y", "base_z", "base_yaw", "base_pitch", "base_roll"]
    assert akr.joint_names[:6] == akr.base_joint_names and akr.nq == 11
    np.testing.assert_allclose(akr.compiled.lower[:6], [-10, -10, -10, -np.pi, -np.pi / 2, -np.pi])
    base = [1.0, -2.0, 1.5, 0.3, -0.4, 0.5]
    pose = akr.compiled.link_pose(akr.q_from(base, np.zeros(5)), "base_link")
    np.testing.assert_allclose(pose, transform(base[:3], base[5:2:-1]), atol=1e-12)


def test_planar_base_puts_the_robot_root_at_x_y_yaw_and_base_height():
    akr = build_akr(synthetic_arm(), "tool0", base_height=0.145)
    pose = akr.compiled.link_pose(akr.q_from([1.0, 2.0, 0.5], np.zeros(5)), "base_link")
    np.testing.assert_allclose(pose, transform([1, 2, 0.145], [0, 0, 0.5]), atol=1e-12)


def test_pairs_the_planner_must_not_see_are_disabled(door_akr):
    akr, _ = door_akr
    pairs = {frozenset(p) for p in akr.compiled.pair_names}
    assert frozenset(("gripper", "handle")) not in pairs  # rides on the gripper
    assert frozenset(("flange", "handle")) not in pairs
    assert frozenset(("frame", "wall")) not in pairs and frozenset(("sign", "wall")) not in pairs  # fixed to world
    assert frozenset(("panel", "wall")) in pairs and frozenset(("gripper", "panel")) in pairs
    assert frozenset(("base_link", "frame")) in pairs and frozenset(("base_link", "wall")) in pairs


def test_user_errors_are_one_line():
    obj = GraspedObject(door(), DOOR_ROOT, {}, "knob", np.eye(4))
    with pytest.raises(SmmpError, match="grasped link 'knob': no such link"):
        build_akr(synthetic_arm(), "tool0", obj=obj)
    with pytest.raises(SmmpError, match="end-effector link 'hand'"):
        build_akr(synthetic_arm(), "hand")
    with pytest.raises(SmmpError, match="base='wheeled'"):
        build_akr(synthetic_arm(), "tool0", base="wheeled")
    with pytest.raises(SmmpError, match="unknown joint"):
        build_akr(synthetic_arm(), "tool0", obj=GraspedObject(door(), DOOR_ROOT, {"nope": 1.0}, "handle", np.eye(4)))
    clash = door()
    clash.links["wrist"] = clash.links.pop("sign")
    clash.links["wrist"].name = "wrist"
    clash.joints["sign_fix"].child = "wrist"
    with pytest.raises(SmmpError, match="link 'wrist' clashes"):
        build_akr(synthetic_arm(), "tool0", obj=GraspedObject(clash, DOOR_ROOT, {}, "handle", np.eye(4)))


def test_named_q_defaults_object_joints_to_their_grasp_values(door_akr):
    akr, q = door_akr
    named = akr.named_q({n: q[i] for i, n in enumerate(akr.joint_names) if n not in ("hinge", "latch")})
    np.testing.assert_allclose(named, q)
    with pytest.raises(SmmpError, match="unknown joint"):
        akr.named_q({"elbow": 1.0})


def test_build_robot_akr_takes_height_limits_and_velocities_from_the_robot_model():
    from types import SimpleNamespace

    from smmp.kinematics.akr import build_robot_akr
    robot = SimpleNamespace(tree=synthetic_arm(), ee_link="tool0", base="floating", base_height=1.0,
                            base_limits={"base_z": (-0.8, 1.5), "base_pitch": (-0.7, 0.7)},
                            velocity={"base_x": 1.0, "base_z": 2.0, "j1": 3.0})
    akr = build_robot_akr(robot)
    c = akr.compiled
    i = {n: k for k, n in enumerate(akr.joint_names)}
    assert (c.lower[i["base_z"]], c.upper[i["base_z"]]) == (-0.8, 1.5)
    assert (c.lower[i["base_pitch"]], c.upper[i["base_pitch"]]) == (-0.7, 0.7)
    assert (c.lower[i["base_x"]], c.upper[i["base_x"]]) == (-10, 10)
    assert (c.velocity[i["base_x"]], c.velocity[i["base_z"]], c.velocity[i["base_y"]]) == (1.0, 2.0, 5.0)
    pose = c.link_pose(akr.q_from([1, 2, 0.5, 0, 0, 0], np.zeros(5)), "base_link")
    np.testing.assert_allclose(pose[:3, 3], [1, 2, 1.5])
