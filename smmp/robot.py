"""Robot models as plain data: a kinematic tree rooted at the base link plus what planners need.

The tree does **not** contain the virtual base joints; the AKR builder adds them on top. The
convention that ties the tree to the world (with the virtual base joints at their values):

- planar base (``x, y, yaw``): world pose of the base frame (the tree root)
  ``= translation(x, y, base_height) @ Rz(yaw)``;
- floating base (``x, y, z, roll, pitch, yaw``):
  ``= translation(x, y, base_height + z) @ Rz(yaw) @ Ry(pitch) @ Rx(roll)``.

:meth:`RobotModel.base_pose` computes exactly this. Virtual base joint names, limits and
velocity limits are given here (``base_joints``, ``base_limits``, ``velocity``) so that every
planner uses the same ones.

``mobile_ur5e`` — the simulated platform of the paper (Husky-sized base, UR5e, Robotiq 2F-85):

- base box 0.99 x 0.67 x 0.39 m (Clearpath Husky outer dimensions), from the floor to 0.39 m;
  the base frame is at its centre at z = 0.145 m (docs/reference-setup.md), so the box spans
  z in [-0.145, 0.245] in the base frame. The base is treated as omnidirectional (paper,
  "Simulation Setup").
- UR5e mounted at the base's rotation centre on its top (base frame z = 0.245), unrotated:
  at the DH zero pose the arm stretches towards the base's -x. DH parameters as published by
  Universal Robots: d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997,
  d6 = 0.0996, alpha = (pi/2, 0, 0, pi/2, -pi/2, 0). Joint i sits at
  ``Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1})`` in the previous link and rotates about its z.
  Limits [-pi, pi] and 3.14 rad/s for every joint (docs/reference-setup.md).
- arm collision geometry: one capsule per moving link, radii 0.075 (shoulder), 0.06 (upper
  arm, 0.138 m shoulder offset along the joint axis as on the real arm), 0.05 (forearm),
  0.045 (wrists).
- gripper (Robotiq 2F-85-like, boxes): palm 0.065 x 0.13 x 0.10 m on the flange, two fingers
  0.022 x 0.012 x 0.06 m whose inner faces are 85 mm apart (the 2F-85 stroke), fingertips
  0.165 m from the flange (2F-85: about 0.163 m). Fingers open and close along the tool y
  axis; the approach direction is the tool z axis.
- ``tcp`` (the end effector): between the fingers, 0.15 m from the flange (15 mm behind the
  fingertips), same orientation as ``tool0``. Grasp poses in problem files are poses of
  ``tcp`` in the grasped link's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from smmp.errors import SmmpError
from smmp.kinematics.akr import base_joint_names
from smmp.kinematics.se3 import rpy_to_matrix, transform
from smmp.kinematics.tree import Box, Capsule, Geometry, Joint, KinematicTree, Link


# UR5e, Universal Robots' published DH parameters (standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha)).
UR5E_DH = {
    "d": (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996),
    "a": (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0),
    "alpha": (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0),
}
UR5E_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
UR5E_LINKS = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link")


@dataclass
class RobotModel:
    """A mobile manipulator: its tree (rooted at the base link) and planning data.

    ``footprint`` is the base's half-extents (x, y) in the base frame, for the 2-D occupancy
    grid of the base (A*). ``velocity`` holds velocity limits of the virtual base joints
    (by the names in ``base_joints``) and of the arm joints. ``home`` is a tucked arm pose.
    """

    name: str
    tree: KinematicTree
    base: str  # "planar" | "floating"
    base_height: float
    arm_joints: list[str]
    ee_link: str
    home: dict[str, float]
    footprint: tuple[float, float]
    velocity: dict[str, float]
    base_limits: dict[str, tuple[float, float]]
    description: str = ""
    notes: dict[str, str] = field(default_factory=dict)
    #: self-collision pairs the kinematic structure keeps apart for every joint value (as an
    #: SRDF's "never in collision"): checking them only fights the safety distance.
    self_collision_exempt: tuple[tuple[str, str], ...] = ()

    @property
    def base_link(self) -> str:
        return self.tree.root

    @property
    def base_joints(self) -> tuple[str, ...]:
        return base_joint_names(self.base)

    def base_pose(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """World pose of the base frame for virtual base joint values (missing ones are 0)."""
        v = {k: float(x) for k, x in (values or {}).items()}
        unknown = set(v) - set(self.base_joints)
        if unknown:
            raise SmmpError(f"robot {self.name!r}: unknown base joint(s) {sorted(unknown)}; "
                            f"allowed: {', '.join(self.base_joints)}")
        T = np.eye(4)
        T[:3, 3] = (v.get("base_x", 0.0), v.get("base_y", 0.0), self.base_height + v.get("base_z", 0.0))
        T[:3, :3] = rpy_to_matrix((v.get("base_roll", 0.0), v.get("base_pitch", 0.0), v.get("base_yaw", 0.0)))
        return T

    def arm_limits(self) -> dict[str, tuple[float, float]]:
        return {n: (self.tree.joints[n].lower, self.tree.joints[n].upper) for n in self.arm_joints}


# -- helpers ------------------------------------------------------------------------------

def _capsule_between(p0, p1, radius: float, name: str) -> Geometry:
    """A capsule whose segment runs from ``p0`` to ``p1`` (link frame)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    length = float(np.linalg.norm(d))
    z = d / length
    # any rotation taking local z onto d
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = (p0 + p1) / 2
    return Geometry(Capsule(radius, length), T, name)


def _box(size, xyz, name: str, rpy=(0.0, 0.0, 0.0)) -> Geometry:
    return Geometry(Box(tuple(float(s) for s in size)), transform(xyz, rpy), name)


def _fixed(tree: KinematicTree, name: str, parent: str, child: str, origin) -> None:
    tree.add_joint(Joint(name, "fixed", parent, child, origin=np.asarray(origin, float)))


def _revolute(tree, name, parent, child, origin, axis, lower, upper, velocity) -> None:
    tree.add_joint(Joint(name, "revolute", parent, child, origin=np.asarray(origin, float),
                         axis=np.asarray(axis, float), lower=lower, upper=upper, velocity=velocity))


def dh_origin(d: float, a: float, alpha: float) -> np.ndarray:
    """``Tz(d) @ Tx(a) @ Rx(alpha)``: the fixed part of one standard-DH step."""
    T = transform((a, 0.0, d), (alpha, 0.0, 0.0))
    return T


# -- the mobile UR5e ----------------------------------------------------------------------

HUSKY_SIZE = (0.99, 0.67, 0.39)  # Clearpath Husky outer dimensions (m)
BASE_FRAME_HEIGHT = 0.145  # docs/reference-setup.md: the base frame sits at z = 0.145 m
ARM_MOUNT_Z = HUSKY_SIZE[2] - BASE_FRAME_HEIGHT  # top of the base box, in the base frame
GRIPPER_TCP = 0.15  # flange to the tcp (between the fingers)


def _ur5e_gripper(tree: KinematicTree, flange_link: str) -> str:
    """Robotiq-2F-85-like gripper (boxes) on ``flange_link``; returns the tcp link name."""
    tree.add_link(Link("gripper_link", [
        _box((0.065, 0.13, 0.10), (0.0, 0.0, 0.055), "palm"),
        _box((0.022, 0.012, 0.06), (0.0, 0.0485, 0.135), "finger_left"),
        _box((0.022, 0.012, 0.06), (0.0, -0.0485, 0.135), "finger_right"),
    ]))
    _fixed(tree, "gripper_mount", flange_link, "gripper_link", np.eye(4))
    tree.add_link(Link("tcp"))
    _fixed(tree, "tcp_joint", "gripper_link", "tcp", transform((0.0, 0.0, GRIPPER_TCP)))
    return "tcp"


def mobile_ur5e() -> RobotModel:
    """Husky-sized omnidirectional base + UR5e (DH) + Robotiq-2F-85-like gripper."""
    lx, ly, lz = HUSKY_SIZE
    tree = KinematicTree(name="mobile_ur5e", root="base_link")
    # base box from the floor (z = -0.145 in the base frame) to its top (z = 0.245)
    tree.add_link(Link("base_link", [_box(HUSKY_SIZE, (0.0, 0.0, lz / 2 - BASE_FRAME_HEIGHT), "base")]))
    tree.add_link(Link("arm_base_link"))  # UR5e DH frame 0, on top of the base at its centre
    _fixed(tree, "arm_mount", "base_link", "arm_base_link", transform((0.0, 0.0, ARM_MOUNT_Z)))

    d, a, alpha = UR5E_DH["d"], UR5E_DH["a"], UR5E_DH["alpha"]
    geoms = {
        # shoulder: vertical capsule over the base flange up to the shoulder-lift axis
        "shoulder_link": [_capsule_between((0, 0, 0.08), (0, 0, d[0]), 0.075, "shoulder")],
        # upper arm: along -x (a2 < 0), offset 0.138 m along the joint axis as on the real arm
        "upper_arm_link": [_capsule_between((0, 0, 0.138), (a[1], 0, 0.138), 0.06, "upper_arm")],
        "forearm_link": [_capsule_between((0, 0, 0.007), (a[2], 0, 0.007), 0.05, "forearm")],
        "wrist_1_link": [_capsule_between((0, 0, 0.0), (0, 0, d[3] - 0.045), 0.045, "wrist_1")],
        "wrist_2_link": [_capsule_between((0, 0, 0.0), (0, 0, d[4] - 0.045), 0.045, "wrist_2")],
        "wrist_3_link": [_capsule_between((0, 0, 0.03), (0, 0, d[5] - 0.045), 0.045, "wrist_3")],
    }
    parent = "arm_base_link"
    origin = np.eye(4)
    for i, (jname, lname) in enumerate(zip(UR5E_JOINTS, UR5E_LINKS)):
        tree.add_link(Link(lname, geoms[lname]))
        _revolute(tree, jname, parent, lname, origin, (0, 0, 1), -math.pi, math.pi, 3.14)
        parent = lname
        origin = dh_origin(d[i], a[i], alpha[i])
    tree.add_link(Link("tool0"))
    _fixed(tree, "tool0_joint", "wrist_3_link", "tool0", origin)  # origin = last DH step
    ee = _ur5e_gripper(tree, "tool0")

    # Tucked: upper arm raised forwards, forearm folded back over the base, gripper pointing
    # straight down 0.1 m above the base top (tcp at base frame (-0.21, -0.13, 0.35)); every
    # arm geometry stays inside the base footprint. Checked in tests/test_robot.py.
    home = {
        "shoulder_pan_joint": 0.0,
        "shoulder_lift_joint": -2.2,
        "elbow_joint": 2.6,
        "wrist_1_joint": -1.971,  # lift + elbow + wrist_1 = -pi/2: tool axis vertical, down
        "wrist_2_joint": -1.571,
        "wrist_3_joint": 0.0,
    }
    velocity = {"base_x": 5.0, "base_y": 5.0, "base_yaw": 5.0, **{j: 3.14 for j in UR5E_JOINTS}}
    return RobotModel(
        name="mobile_ur5e",
        tree=tree,
        base="planar",
        base_height=BASE_FRAME_HEIGHT,
        arm_joints=list(UR5E_JOINTS),
        ee_link=ee,
        home=home,
        footprint=(lx / 2, ly / 2),
        velocity=velocity,
        base_limits={"base_x": (-10.0, 10.0), "base_y": (-10.0, 10.0), "base_yaw": (-math.pi, math.pi)},
        # Each pair is one joint apart with the joint axis through both capsules: their
        # distance depends on that joint only and stays positive (>= 9 mm, 31 mm, 60 mm over
        # 3000 random arm configurations; tests/test_robot.py checks it again).
        self_collision_exempt=(("wrist_1_link", "wrist_3_link"), ("forearm_link", "wrist_2_link"),
                               ("wrist_2_link", "gripper_link")),
        description="Husky-sized omnidirectional base (0.99 x 0.67 x 0.39 m), UR5e from DH, "
                    "Robotiq-2F-85-like gripper",
    )


# -- the aerial manipulator -----------------------------------------------------------------

def aerial_manipulator() -> RobotModel:
    """Small over-actuated flying body (boxes) with a 3-DoF arm and a small gripper.

    Our dimensions (the paper's UAM: four Crazyflie-based thrust modules on passive gimbals,
    a 3-DoF arm of Dynamixel XC330 servos and a parallel gripper):

    - body: frame plate 0.5 x 0.5 x 0.06 m, electronics box 0.16 x 0.12 x 0.05 m under it;
      base frame at the plate centre; ``base_height`` 1.0 m (virtual z = 0 hovers at 1 m).
    - arm under the body centre: shoulder pitch (y axis) 0.07 m below the plate, upper link
      0.15 m, elbow pitch (y), forearm 0.12 m, wrist roll (x), gripper; at zero the arm points
      forward (+x). Limits: pitches [-2.0, 2.0] rad, roll [-pi, pi]; 3.0 rad/s.
    - gripper: palm 0.04 x 0.06 x 0.03 m, fingers 0.015 x 0.008 x 0.04 m, 40 mm opening;
      ``tcp`` 0.06 m past the wrist, between the fingers; approach along the tcp z axis.
    - floating base limits: x, y +-10 m, z [-0.8, 1.5] m (1 m relative hover height),
      roll/pitch +-pi/4, yaw +-pi; velocities 1 m/s and 1 rad/s.
    """
    tree = KinematicTree(name="aerial_manipulator", root="body_link")
    tree.add_link(Link("body_link", [
        _box((0.5, 0.5, 0.06), (0.0, 0.0, 0.0), "frame"),
        _box((0.16, 0.12, 0.05), (0.0, 0.0, -0.055), "electronics"),
    ]))
    tree.add_link(Link("arm_link_1", [_capsule_between((0.02, 0, 0), (0.15, 0, 0), 0.02, "upper")]))
    # the forearm capsule stops 17 mm short of the palm, which the wrist roll turns about
    # the forearm's own axis (up to 0.12 it overlapped the palm at every joint value)
    tree.add_link(Link("arm_link_2", [_capsule_between((0.02, 0, 0), (0.10, 0, 0), 0.018, "fore")]))
    tree.add_link(Link("arm_link_3", [_capsule_between((0.0, 0, 0), (0.02, 0, 0), 0.018, "wrist")]))
    # pitch joints rotate about +y; positive pitch turns the arm down (right-hand rule about y
    # turns +x towards -z), so the arm hangs below the body for positive values
    _revolute(tree, "arm_joint_1", "body_link", "arm_link_1", transform((0.0, 0.0, -0.11)), (0, 1, 0), -2.0, 2.0, 3.0)
    _revolute(tree, "arm_joint_2", "arm_link_1", "arm_link_2", transform((0.15, 0.0, 0.0)), (0, 1, 0), -2.0, 2.0, 3.0)
    _revolute(tree, "arm_joint_3", "arm_link_2", "arm_link_3", transform((0.12, 0.0, 0.0)), (1, 0, 0),
              -math.pi, math.pi, 3.0)
    # gripper: approach (tcp z) along the arm's x axis
    R_approach = (0.0, math.pi / 2, 0.0)  # Ry(pi/2) maps z onto +x
    tree.add_link(Link("gripper_link", [
        _box((0.03, 0.06, 0.04), (0.0, 0.0, 0.015), "palm"),
        _box((0.015, 0.008, 0.04), (0.0, 0.024, 0.05), "finger_left"),
        _box((0.015, 0.008, 0.04), (0.0, -0.024, 0.05), "finger_right"),
    ]))
    _fixed(tree, "gripper_mount", "arm_link_3", "gripper_link", transform((0.02, 0.0, 0.0), R_approach))
    tree.add_link(Link("tcp"))
    _fixed(tree, "tcp_joint", "gripper_link", "tcp", transform((0.0, 0.0, 0.06)))
    joints = ["arm_joint_1", "arm_joint_2", "arm_joint_3"]
    return RobotModel(
        name="aerial_manipulator",
        tree=tree,
        base="floating",
        base_height=1.0,
        arm_joints=joints,
        ee_link="tcp",
        home={"arm_joint_1": 1.4, "arm_joint_2": -1.2, "arm_joint_3": 0.0},
        footprint=(0.25, 0.25),
        velocity={"base_x": 1.0, "base_y": 1.0, "base_z": 1.0, "base_roll": 1.0, "base_pitch": 1.0,
                  "base_yaw": 1.0, **{j: 3.0 for j in joints}},
        base_limits={"base_x": (-10.0, 10.0), "base_y": (-10.0, 10.0), "base_z": (-0.8, 1.5),
                     "base_roll": (-math.pi / 4, math.pi / 4), "base_pitch": (-math.pi / 4, math.pi / 4),
                     "base_yaw": (-math.pi, math.pi)},
        # the wrist roll turns the gripper about the forearm's own axis: their distance (17 mm)
        # is the same for every joint value (tests/test_robot.py), so checking it only
        # fights the safety distance
        self_collision_exempt=(("arm_link_2", "gripper_link"),),
        description="floating 0.5 m body (boxes) with a 3-DoF arm (capsules) and a small gripper",
    )


ROBOTS: dict[str, Callable[[], RobotModel]] = {
    "mobile_ur5e": mobile_ur5e,
    "aerial_manipulator": aerial_manipulator,
}


def robot_by_name(name: str, where: str = "robot") -> RobotModel:
    """A fresh model of the named built-in robot; ``where`` prefixes the error message."""
    if not isinstance(name, str) or name not in ROBOTS:
        raise SmmpError(f"{where}: unknown robot {name!r}; allowed: {', '.join(ROBOTS)}")
    return ROBOTS[name]()
