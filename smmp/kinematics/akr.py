"""The Augmented Kinematic Representation (paper, "AKR Modeling").

One kinematic tree ``world -> virtual base -> robot -> attachment -> inverted object``, so a
planner moves base, arm and object joints together. Built per action; compiling it with
pinocchio/coal is part of the build.

Virtual base (joints named as below, q in this order):

- ``planar``: ``base_x``, ``base_y`` (prismatic, [-10, 10] m), ``base_yaw`` (revolute about z,
  [-pi, pi]); velocity limit 5 for each.
- ``floating``: ``base_x``, ``base_y``, ``base_z`` (prismatic, [-10, 10] m), then ``base_yaw``
  (about z, [-pi, pi]), ``base_pitch`` (about the new y, [-pi/2, pi/2]: no gimbal lock),
  ``base_roll`` (about the new x, [-pi, pi]); velocity limit 5. The rotation is
  Rz(yaw) Ry(pitch) Rx(roll), the URDF rpy convention.

The robot tree's root frame (the base frame) is placed at ``(x, y, base_height [+ z])`` with
the base rotation, i.e. ``translation(x, y, base_height + z) @ Rz(yaw) Ry(pitch) Rx(roll)``,
the convention of ``smmp.robot.RobotModel.base_pose``. Pass the robot's ``base_height``
(0.145 m for the mobile UR5e); the default 0 suits trees rooted on the floor.
:func:`build_robot_akr` takes all of that from a robot model.

AKR q order: base joints, the robot's moving joints (robot tree order), the object joints on
the path from the grasped link to the object's old root (object joints elsewhere are frozen
as fixed joints at their current values, as the paper treats side branches as static).
Object joints keep their names, limits and sign convention (see ``invert_tree``).

Chain constraint ``h_chain(q) = 0`` keeps the object's old root (the *anchor*) where it was:

- ``fixed``: 6-D, ``log6(W^-1 oM_anchor(q))`` (translation then rotation, local frame).
- ``planar``: 3-D, ``[z - z0, (R u)_x, (R u)_y]`` with ``R`` the anchor rotation and
  ``u = R0^T e_z`` the world vertical seen from the anchor at its start pose: zero iff the
  anchor is at its height and only turned about the world vertical (roll and pitch kept).
- ``floating``: no constraint (a rigid object carried by the gripper).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterable, Mapping, Sequence

import numpy as np
import pinocchio as pin

from smmp.errors import SmmpError
from smmp.kinematics.compile import CompiledModel, StaticObstacle, compile_tree
from smmp.kinematics.fk import joint_transform
from smmp.kinematics.inversion import invert_tree
from smmp.kinematics.tree import Joint, KinematicTree, Link

WORLD = "world"
ATTACHMENT = "attachment"
BASE_TYPES = ("planar", "floating")
ROOT_CONSTRAINTS = ("fixed", "planar", "floating")
_X, _Y, _Z = np.eye(3)
#: The virtual base joints of each base type, in kinematic order (the one home of their
#: names): name, type, axis, default lower and upper limit.
BASE_JOINTS = {
    "planar": [("base_x", "prismatic", _X, -10.0, 10.0), ("base_y", "prismatic", _Y, -10.0, 10.0),
               ("base_yaw", "revolute", _Z, -np.pi, np.pi)],
    "floating": [("base_x", "prismatic", _X, -10.0, 10.0), ("base_y", "prismatic", _Y, -10.0, 10.0),
                 ("base_z", "prismatic", _Z, -10.0, 10.0), ("base_yaw", "revolute", _Z, -np.pi, np.pi),
                 ("base_pitch", "revolute", _Y, -np.pi / 2, np.pi / 2),
                 ("base_roll", "revolute", _X, -np.pi, np.pi)],
}
BASE_VELOCITY = 5.0


def base_joint_names(base: str) -> tuple[str, ...]:
    """Names of the virtual base joints of a ``planar`` or ``floating`` base."""
    return tuple(spec[0] for spec in BASE_JOINTS[base])


@dataclass
class GraspedObject:
    """The object held by the gripper, as it is at grasp time."""

    tree: KinematicTree
    root_pose: np.ndarray  # world pose of the object's root link
    joint_values: Mapping[str, float]  # current values of the object's moving joints (absent: 0)
    grasped_link: str
    attachment: np.ndarray  # pose of the grasped link frame in the end-effector frame
    root_constraint: str = "fixed"  # "fixed" | "planar" | "floating"


@dataclass(eq=False)
class AKR:
    """An AKR tree, its compiled model, index arrays into q and the chain constraint."""

    tree: KinematicTree
    compiled: CompiledModel
    ee_link: str
    base_type: str
    base_joint_names: list[str]
    arm_joint_names: list[str]
    object_joint_names: list[str]
    base_dofs: np.ndarray
    arm_dofs: np.ndarray
    object_dofs: np.ndarray
    obj: GraspedObject | None = None
    anchor_link: str | None = None
    frozen_object_values: dict[str, float] = field(default_factory=dict)  # side-branch joints
    _anchor_inv: pin.SE3 | None = field(default=None, repr=False)
    _up: np.ndarray | None = field(default=None, repr=False)

    @property
    def base_link(self) -> str:
        """The robot link carried by the virtual base (the mobile base body)."""
        return self.tree.joints[self.base_joint_names[-1]].child

    @property
    def nq(self) -> int:
        return self.compiled.nq

    def base_dof(self, name: str) -> int | None:
        """Index into q of the virtual base joint ``name`` (``base_yaw``, ``base_z``, ...),
        or None when this base has no such joint."""
        return int(self.base_dofs[self.base_joint_names.index(name)]) if name in self.base_joint_names else None

    @property
    def joint_names(self) -> list[str]:
        return self.compiled.joint_names

    @property
    def constraint(self) -> str:
        return "floating" if self.obj is None else self.obj.root_constraint

    @property
    def chain_dim(self) -> int:
        return {"fixed": 6, "planar": 3, "floating": 0}[self.constraint]

    # -- configurations ------------------------------------------------------------------
    def q_from(self, base, arm, object_values: Mapping[str, float] | None = None) -> np.ndarray:
        """AKR q from base values, arm values (robot order) and object joint values by name.

        Object joints absent from ``object_values`` take the grasp-time values.
        """
        q = np.zeros(self.nq)
        q[self.base_dofs] = np.asarray(base, dtype=float)
        q[self.arm_dofs] = np.asarray(arm, dtype=float)
        values = dict(self.obj.joint_values) if self.obj else {}
        values.update(object_values or {})
        q[self.object_dofs] = [float(values.get(n, 0.0)) for n in self.object_joint_names]
        return q

    def named_q(self, values: Mapping[str, float]) -> np.ndarray:
        """AKR q from values by joint name (absent: grasp-time object value, else 0).

        Names of frozen side-branch object joints are accepted and ignored.
        """
        defaults = dict(self.obj.joint_values) if self.obj else {}
        unknown = set(values) - set(self.joint_names) - set(self.frozen_object_values)
        if unknown:
            raise SmmpError(f"AKR: unknown joint(s) {sorted(unknown)} (joints: {', '.join(self.joint_names)})")
        return np.array([float(values.get(n, defaults.get(n, 0.0))) for n in self.joint_names])

    def object_values(self, q) -> dict[str, float]:
        """All object joint values at ``q`` (path joints from q, side branches frozen)."""
        q = np.asarray(q, dtype=float)
        out = dict(self.frozen_object_values)
        out.update({n: float(q[i]) for n, i in zip(self.object_joint_names, self.object_dofs)})
        return out

    # -- chain constraint ----------------------------------------------------------------
    def chain_residual(self, q) -> np.ndarray:
        if self.chain_dim == 0:
            return np.zeros(0)
        c = self.compiled
        pin.forwardKinematics(c.model, c.data, np.asarray(q, dtype=float))
        return self._chain_value(pin.updateFramePlacement(c.model, c.data, c.link_frame[self.anchor_link]))

    def chain_jacobian(self, q) -> np.ndarray:
        """(chain_dim, nq) analytic Jacobian of :meth:`chain_residual`."""
        return self.chain_terms(q)[1]

    def chain_terms(self, q) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`chain_residual` and :meth:`chain_jacobian` at ``q`` from one kinematics
        pass (the optimiser's and IK's rows need both)."""
        R, J = self.chain_terms_many(np.asarray(q, dtype=float).reshape(1, -1))
        return R[0], J[0]

    def chain_terms_many(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`chain_terms` at every row of ``Q`` (m, nq): ``(m, chain_dim)`` and
        ``(m, chain_dim, nq)``. pinocchio gives each row's anchor pose and Jacobian; the
        products that turn them into the chain's are one numpy operation for all rows (IK
        asks at every seed in flight, the optimiser at every waypoint): 4.7 µs a row on the
        drawer against 6.1 µs row by row."""
        m, k, nq = len(Q), self.chain_dim, self.nq
        if k == 0:
            return np.zeros((m, 0)), np.zeros((m, 0, nq))
        c = self.compiled
        model, data, fid = c.model, c.data, c.link_frame[self.anchor_link]
        fixed = self.constraint == "fixed"
        frame = pin.ReferenceFrame.LOCAL if fixed else pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        J = np.empty((m, 6, model.nv))
        R = np.empty((m, k))
        L = np.empty((m, 6, 6)) if fixed else np.empty((m, 3))  # log6's Jacobian, or R u (planar)
        for i, q in enumerate(Q):
            pin.computeJointJacobians(model, data, q)  # includes forward kinematics
            oMa = pin.updateFramePlacement(model, data, fid)
            J[i] = pin.getFrameJacobian(model, data, fid, frame).reshape(6, model.nv)  # a vector when nv == 1
            if fixed:
                M = self._anchor_inv * oMa
                R[i], L[i] = pin.log6(M).vector, pin.Jlog6(M)
            else:
                R[i], L[i] = self._chain_value(oMa), oMa.rotation @ self._up
        if fixed:
            return R, L @ J
        v, w = L[:, :, None], J[:, 3:]  # d(R u) = ω × (R u): its x and y rows
        dx = v[:, 2] * w[:, 1] - v[:, 1] * w[:, 2]
        dy = v[:, 0] * w[:, 2] - v[:, 2] * w[:, 0]
        return R, np.stack([J[:, 2], dx, dy], axis=1)

    def _chain_value(self, oMa) -> np.ndarray:
        if self.constraint == "fixed":
            return pin.log6(self._anchor_inv * oMa).vector
        v = oMa.rotation @ self._up
        return np.array([oMa.translation[2] - self.obj.root_pose[2, 3], v[0], v[1]])


def build_akr(robot_tree: KinematicTree, ee_link: str, base: str = "planar", obj: GraspedObject | None = None,
              static: Iterable[StaticObstacle] = (), disabled_pairs: Iterable[Sequence[str]] = (),
              base_height: float = 0.0, base_limits: Mapping[str, tuple[float, float]] | None = None,
              base_velocity: Mapping[str, float] | None = None, self_collision: bool = True) -> AKR:
    """Build and compile the AKR of ``robot_tree`` (+ the grasped ``obj``) in a static scene.

    ``base_limits`` / ``base_velocity`` override the default limits of virtual base joints
    by name (other names in them are ignored, so a robot's full velocity table can be passed).

    Pairs disabled automatically: the grasped link rides rigidly on the end effector (so it
    is never checked against links fixed to it); for a ``fixed`` root, the object's parts
    that stay rigid with its root (they do not move while the chain holds) are not checked
    against static obstacles, which they usually touch (walls, floor).
    """
    if base not in BASE_TYPES:
        raise SmmpError(f"AKR: base='{base}': unknown base type (expected {', '.join(BASE_TYPES)})")
    if ee_link not in robot_tree.links:
        raise SmmpError(f"{robot_tree.name}: end-effector link '{ee_link}': no such link")
    static = list(static)
    tree = KinematicTree(name=robot_tree.name if obj is None else f"{robot_tree.name}+{obj.tree.name}", root=WORLD)
    tree.add_link(Link(WORLD))
    base_names, parent = [], WORLD
    spec = BASE_JOINTS[base]
    for k, (name, jtype, axis, lo, hi) in enumerate(spec):
        lo, hi = (base_limits or {}).get(name, (lo, hi))
        velocity = float((base_velocity or {}).get(name, BASE_VELOCITY))
        child = robot_tree.root if k == len(spec) - 1 else f"{name}_link"
        origin = np.eye(4)
        if k == 0:
            origin[2, 3] = base_height
        if child != robot_tree.root:
            tree.add_link(Link(child))
        tree.add_joint(Joint(name, jtype, parent, child, origin, axis.copy(), float(lo), float(hi), velocity))
        base_names.append(name)
        parent = child
    _add_links(tree, robot_tree, robot_tree.name)
    _add_joints(tree, robot_tree, robot_tree.name)
    arm_names = [j.name for j in robot_tree.moving_joints()]
    object_names: list[str] = []
    frozen: dict[str, float] = {}
    disabled = [tuple(p) for p in disabled_pairs]
    anchor = None
    if obj is not None:
        object_names, frozen, anchor = _attach(tree, obj, ee_link)
        if obj.root_constraint == "fixed":
            statics = [s[0] for s in static]
            disabled += [(link, s) for link in _rigid_with_root(obj, frozen) for s in statics
                         if tree.links[link].geometries]
    compiled = compile_tree(tree, static=static, disabled_pairs=disabled, self_collision=self_collision)
    index = {n: i for i, n in enumerate(compiled.joint_names)}
    akr = AKR(tree=tree, compiled=compiled, ee_link=ee_link, base_type=base, base_joint_names=base_names,
              arm_joint_names=arm_names, object_joint_names=object_names,
              base_dofs=np.array([index[n] for n in base_names], dtype=int),
              arm_dofs=np.array([index[n] for n in arm_names], dtype=int),
              object_dofs=np.array([index[n] for n in object_names], dtype=int),
              obj=obj, anchor_link=anchor, frozen_object_values=frozen)
    if obj is not None:
        akr._anchor_inv = pin.SE3(np.asarray(obj.root_pose, dtype=float)).inverse()
        akr._up = np.asarray(obj.root_pose, dtype=float)[:3, :3].T @ _Z
    return akr


def _add_links(tree: KinematicTree, part: KinematicTree, what: str) -> None:
    for name, link in part.links.items():
        if name in tree.links:
            raise SmmpError(f"{what}: link '{name}' clashes with a link of the AKR (robot, virtual base "
                            f"or object); rename it")
        tree.add_link(Link(name, list(link.geometries)))


def _add_joints(tree: KinematicTree, part: KinematicTree, what: str) -> None:
    for name, j in part.joints.items():
        if name in tree.joints:
            raise SmmpError(f"{what}: joint '{name}' clashes with a joint of the AKR (robot, virtual base "
                            f"or object); rename it")
        tree.add_joint(replace(j, origin=j.origin.copy(), axis=j.axis.copy()))


def _attach(tree: KinematicTree, obj: GraspedObject, ee_link: str):
    """Append the attachment joint and the object inverted at the grasped link."""
    ot = obj.tree
    if obj.grasped_link not in ot.links:
        raise SmmpError(f"{ot.name}: grasped link '{obj.grasped_link}': no such link")
    if obj.root_constraint not in ROOT_CONSTRAINTS:
        raise SmmpError(f"{ot.name}: root constraint '{obj.root_constraint}': expected {', '.join(ROOT_CONSTRAINTS)}")
    path = {j.name for j in ot.path_from_root(obj.grasped_link)}
    frozen = {j.name: float(obj.joint_values.get(j.name, 0.0)) for j in ot.moving_joints() if j.name not in path}
    unknown = set(obj.joint_values) - {j.name for j in ot.moving_joints()}
    if unknown:
        raise SmmpError(f"{ot.name}: joint values for unknown joint(s) {sorted(unknown)}")
    rigid = KinematicTree(ot.name, ot.root, dict(ot.links))
    for j in ot.joints.values():
        if j.name in frozen:  # side branch: frozen at its current value
            j = Joint(j.name, "fixed", j.parent, j.child, joint_transform(j, frozen[j.name]))
        rigid.add_joint(j)
    inverted = invert_tree(rigid, obj.grasped_link)
    if ATTACHMENT in tree.joints or ATTACHMENT in inverted.joints:
        raise SmmpError(f"{ot.name}: joint name '{ATTACHMENT}' is reserved")
    _add_links(tree, inverted, ot.name)
    tree.add_joint(Joint(ATTACHMENT, "fixed", ee_link, obj.grasped_link, np.asarray(obj.attachment, dtype=float)))
    _add_joints(tree, inverted, ot.name)
    names = [j.name for j in inverted.moving_joints()]
    return names, frozen, ot.root


def _rigid_with_root(obj: GraspedObject, frozen: Mapping[str, float]) -> list[str]:
    """Object links connected to the old root by fixed (or frozen) joints only."""
    ot = obj.tree
    out, todo = [], [ot.root]
    while todo:
        link = todo.pop()
        out.append(link)
        todo.extend(j.child for j in ot.child_joints(link) if j.type == "fixed" or j.name in frozen)
    return out


def build_robot_akr(robot, obj: GraspedObject | None = None, static: Iterable[StaticObstacle] = (),
                    disabled_pairs: Iterable[Sequence[str]] = (), self_collision: bool = True) -> AKR:
    """:func:`build_akr` for a robot model with ``tree``, ``ee_link``, ``base``, ``base_height``,
    ``base_limits`` and ``velocity`` (duck-typed: ``smmp.robot.RobotModel``)."""
    disabled = [*disabled_pairs, *getattr(robot, "self_collision_exempt", ())]
    return build_akr(robot.tree, robot.ee_link, base=robot.base, obj=obj, static=static,
                     disabled_pairs=disabled, base_height=robot.base_height,
                     base_limits=getattr(robot, "base_limits", None), base_velocity=getattr(robot, "velocity", None),
                     self_collision=self_collision)
