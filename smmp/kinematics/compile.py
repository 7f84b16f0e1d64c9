"""Compile a :class:`KinematicTree` to a pinocchio ``Model`` + coal ``GeometryModel``.

The tree stays the source of truth; a :class:`CompiledModel` is a cache for fast FK,
Jacobians and collision queries. Conventions:

- every moving joint is one pinocchio joint with nq = nv = 1, so ``q[i]`` is the value of
  ``joint_names[i]``: the tree's moving joints in insertion order. That needs insertion
  order to be parent-first (``load_urdf``, ``invert_tree`` and ``build_akr`` guarantee it);
  a tree that is not gets depth-first, parent-first order instead.
- axes equal to +-x/y/z use ``JointModelRX/RY/RZ/PX/PY/PZ`` (a negative axis is handled by
  turning the joint frame by pi, invisible to users); other axes the ``...Unaligned`` models.
- fixed joints are not pinocchio joints: their child links are frames on the parent joint.
  Every link gets a frame named like the link.
- geometry: Box/Sphere/Cylinder/Capsule map to coal shapes (cylinder and capsule along z;
  coal takes the full cylinder length and the capsule's segment length, as our shapes do);
  a Mesh is loaded once per (file, scale) and replaced by its convex hull, because BVH
  distances are slow (about 200 µs for a 1,000-triangle mesh against a box, 3–9 µs for its
  hull) and their witness points jump between triangles, so their gradients are useless.
- collision pairs: every geometry on a moving link vs every static geometry, plus self pairs
  between links that are neither rigidly fixed together nor directly connected by a moving
  joint (geometry-less links, such as tool frames or inversion helpers, are transparent
  for "directly"), minus ``disabled_pairs`` (pairs of link or static names).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Iterable, Sequence

import coal
import numpy as np
import pinocchio as pin

from smmp.errors import SmmpError
from smmp.kinematics.tree import Box, Capsule, Cylinder, Joint, KinematicTree, Mesh, Shape, Sphere, preorder

LOCAL_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_REVOLUTE = (pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)
_PRISMATIC = (pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ)
_FLIP = (  # rotation by pi mapping +e_i to -e_i
    np.diag([-1.0, -1.0, 1.0]),
    np.diag([-1.0, -1.0, 1.0]),
    np.diag([1.0, -1.0, -1.0]),
)

StaticObstacle = tuple[str, Shape, np.ndarray]


@dataclass(eq=False)
class CompiledModel:
    """pinocchio/coal model of a tree plus the index maps planners need."""

    model: pin.Model
    data: pin.Data
    geom_model: pin.GeometryModel
    geom_data: pin.GeometryData
    joint_names: list[str]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    link_frame: dict[str, int]  # link name -> pinocchio frame id
    link_joint: dict[str, int]  # link name -> pinocchio joint id carrying it (0 = world)
    geom_owner: list[str]  # geometry index -> link or static name
    static_names: list[str]
    pair_geoms: np.ndarray  # (k, 2) geometry indices of each collision pair
    pair_joints: np.ndarray  # (k, 2) pinocchio joint ids of both geometries
    pair_names: list[tuple[str, str]]  # owners of both geometries
    cache: dict = field(default_factory=dict, repr=False)  # derived data of other modules
    _margin: float = field(default=0.0, repr=False)

    @property
    def nq(self) -> int:
        return self.model.nq

    def static_pair_mask(self, links=None) -> np.ndarray:
        """Boolean mask over ``pair_names``: pairs of a static obstacle and a link (any
        link, or one of ``links``)."""
        key = ("static_pair_mask", None if links is None else frozenset(links))
        if key not in self.cache:
            statics = set(self.static_names)
            keep = (lambda o: o not in statics) if links is None else key[1].__contains__
            self.cache[key] = np.array([(a in statics and keep(b)) or (b in statics and keep(a))
                                        for a, b in self.pair_names], dtype=bool)
        return self.cache[key]

    def joint_index(self, name: str) -> int:
        return self.joint_names.index(name)

    def neutral(self) -> np.ndarray:
        """Zero, moved into the limits where zero is outside them."""
        return np.clip(np.zeros(self.nq), self.lower, self.upper)

    def clip(self, q) -> np.ndarray:
        return np.clip(np.asarray(q, dtype=float), self.lower, self.upper)

    def within_limits(self, q, tol: float = 1e-9) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def frame_id(self, link: str) -> int:
        try:
            return self.link_frame[link]
        except KeyError:
            raise KeyError(f"no link '{link}' in the compiled model") from None

    def link_pose(self, q, link: str) -> np.ndarray:
        """World pose (4x4) of ``link`` at ``q``."""
        fid = self.frame_id(link)
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def link_poses(self, q) -> dict[str, np.ndarray]:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return {n: self.data.oMf[f].homogeneous for n, f in self.link_frame.items()}

    def frame_jacobian(self, q, link: str, reference=LOCAL_WORLD_ALIGNED) -> np.ndarray:
        """6 x nq Jacobian (linear; angular) of ``link``'s frame."""
        J = pin.computeFrameJacobian(self.model, self.data, np.asarray(q, dtype=float),
                                     self.frame_id(link), reference)
        return J.reshape(6, self.model.nv)  # eigenpy turns a 6x1 matrix into a vector

    def set_margin(self, margin: float) -> None:
        """Security margin of every collision request (collision means distance < margin)."""
        if margin != self._margin:
            for req in self.geom_data.collisionRequests:
                req.security_margin = margin
            self._margin = margin

    def in_collision(self, q, margin: float = 0.0) -> bool:
        """True if any active pair is closer than ``margin`` (stops at the first hit)."""
        self.set_margin(margin)
        return bool(pin.computeCollisions(self.model, self.data, self.geom_model, self.geom_data,
                                          np.asarray(q, dtype=float), True))

    def in_collision_many(self, Q) -> np.ndarray:
        """(m,) bool: :meth:`in_collision` at margin 0 at every row of ``Q`` (m, nq), in one
        C++ call through coal's AABB-tree broad phase (pinocchio's
        ``BroadPhaseManagerPool``): about 10 µs a configuration against 23 µs for
        :meth:`in_collision` on the door's trajectories, which tests every pair.

        The pool is built for each call (0.3-0.4 ms on the door and drawer): coal's cached
        GJK guesses live in it, and a pool kept from call to call made the answer depend on
        what was asked before (the same seed planned twice gave other trajectories)."""
        Q = np.asarray(Q, dtype=float).reshape(-1, self.nq)
        pool = pin.BroadPhaseManagerPool_DynamicAABBTreeCollisionManager(self.model, self.geom_model, 1)
        return np.asarray(pin.computeCollisionsInParallel(1, pool, np.asfortranarray(Q.T), True, False), dtype=bool)

    def colliding_pair_ids(self, q, margin: float = 0.0) -> list[int]:
        """Indices (into ``pair_names``) of every pair closer than ``margin`` (not the hot path)."""
        self.set_margin(margin)
        pin.computeCollisions(self.model, self.data, self.geom_model, self.geom_data,
                              np.asarray(q, dtype=float), False)
        return [k for k, r in enumerate(self.geom_data.collisionResults) if r.isCollision()]

    def colliding_pairs(self, q, margin: float = 0.0) -> list[tuple[str, str]]:
        """Owner names of every pair closer than ``margin`` (for reports, not the hot path)."""
        return [self.pair_names[k] for k in self.colliding_pair_ids(q, margin)]


def _history_free(gd: pin.GeometryData) -> pin.GeometryData:
    """``gd`` with GJK started from coal's default guess in every distance query, not from
    the previous query of the same pair (pinocchio enables that cache): with it, a distance
    depended on what had been asked before, in the last bits, and an IK seed iterated on
    such distances could end at another solution (measured: the same seeds solved twice in
    one process ended up to 4.9 rad apart); without it, a distance is a function of the
    configuration, at no measurable cost to the distance queries. Collision queries keep
    the cache: their answer is a yes or no that the guess does not change away from
    contact, and on a densely sampled path (the validator's) the cache made them 1.35x
    faster."""
    with warnings.catch_warnings():  # deprecated in coal, yet set by pinocchio and still read
        warnings.simplefilter("ignore", DeprecationWarning)
        for req in gd.distanceRequests:
            req.enable_cached_gjk_guess = False
    return gd


def compile_tree(tree: KinematicTree, root_pose=None, static: Iterable[StaticObstacle] = (),
                 disabled_pairs: Iterable[Sequence[str]] = (), self_collision: bool = True) -> CompiledModel:
    """Build the pinocchio/coal models of ``tree`` with its root link at ``root_pose``."""
    root_pose = np.eye(4) if root_pose is None else np.asarray(root_pose, dtype=float)
    model = pin.Model()
    model.name = tree.name
    link_joint = {tree.root: 0}
    link_place = {tree.root: root_pose}  # link frame in its pinocchio joint frame
    names, lower, upper, velocity = [], [], [], []
    for j in _build_order(tree):
        pj, P = link_joint[j.parent], link_place[j.parent]
        if j.type == "fixed":
            link_joint[j.child], link_place[j.child] = pj, P @ j.origin
            continue
        jmodel, flip = _joint_model(j)
        placement = P @ j.origin
        placement[:3, :3] = placement[:3, :3] @ flip
        jid = model.addJoint(pj, jmodel, _se3(placement), j.name,
                             max_effort=np.array([np.inf]), max_velocity=np.array([j.velocity]),
                             min_config=np.array([j.lower]), max_config=np.array([j.upper]))
        child = np.eye(4)
        child[:3, :3] = flip.T
        link_joint[j.child], link_place[j.child] = jid, child
        names.append(j.name)
        lower.append(j.lower)
        upper.append(j.upper)
        velocity.append(j.velocity)
    link_frame = {}
    for link in tree.links:
        if link not in link_joint:
            raise ValueError(f"{tree.name}: link '{link}' is not connected to root '{tree.root}'")
        link_frame[link] = model.addFrame(
            pin.Frame(link, link_joint[link], _se3(link_place[link]), pin.FrameType.OP_FRAME))

    gm = pin.GeometryModel()
    owner: list[str] = []
    for link in tree.links.values():
        for i, g in enumerate(link.geometries):
            placement = link_place[link.name] @ g.origin
            gm.addGeometryObject(pin.GeometryObject(f"{link.name}/{g.name or i}", link_joint[link.name],
                                                    link_frame[link.name], _se3(placement), _coal_shape(g.shape)))
            owner.append(link.name)
    static = list(static)
    static_names = []
    for name, shape, pose in static:
        if name in tree.links or name in static_names:
            raise SmmpError(f"{tree.name}: static obstacle '{name}': name already used by a link or obstacle")
        gm.addGeometryObject(pin.GeometryObject(name, 0, 0, _se3(np.asarray(pose, dtype=float)), _coal_shape(shape)))
        owner.append(name)
        static_names.append(name)

    pairs = _collision_pairs(tree, link_joint, owner, set(static_names), _disabled(disabled_pairs, tree, static_names),
                             self_collision)
    for a, b in pairs:
        gm.addCollisionPair(pin.CollisionPair(a, b))
    gd = _history_free(pin.GeometryData(gm))
    geom_joint = [link_joint.get(o, 0) for o in owner]
    pair_geoms = np.array(pairs, dtype=int).reshape(-1, 2)
    return CompiledModel(
        model=model, data=model.createData(), geom_model=gm, geom_data=gd, joint_names=names,
        lower=np.array(lower, dtype=float), upper=np.array(upper, dtype=float),
        velocity=np.array(velocity, dtype=float), link_frame=link_frame, link_joint=link_joint,
        geom_owner=owner, static_names=static_names, pair_geoms=pair_geoms,
        pair_joints=np.array([[geom_joint[a], geom_joint[b]] for a, b in pairs], dtype=int).reshape(-1, 2),
        pair_names=[(owner[a], owner[b]) for a, b in pairs],
    )


def _build_order(tree: KinematicTree) -> list[Joint]:
    """Insertion order if every joint's parent link is placed before it, else depth-first."""
    placed = {tree.root}
    for j in tree.joints.values():
        if j.parent not in placed:
            return preorder(list(tree.joints.values()), tree.root)
        placed.add(j.child)
    return list(tree.joints.values())


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _joint_model(j: Joint):
    """pinocchio joint model and the frame turn (3x3) that makes a negative unit axis positive."""
    axis = np.asarray(j.axis, dtype=float)
    i = int(np.argmax(np.abs(axis)))
    if abs(abs(axis[i]) - 1.0) < 1e-12 and np.abs(np.delete(axis, i)).max() < 1e-12:
        flip = np.eye(3) if axis[i] > 0 else _FLIP[i]
        return (_REVOLUTE if j.type == "revolute" else _PRISMATIC)[i](), flip
    cls = pin.JointModelRevoluteUnaligned if j.type == "revolute" else pin.JointModelPrismaticUnaligned
    return cls(axis / np.linalg.norm(axis)), np.eye(3)


def _coal_shape(shape: Shape):
    if isinstance(shape, Box):
        return coal.Box(*shape.size)
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius)
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius, shape.length)
    if isinstance(shape, Capsule):
        return coal.Capsule(shape.radius, shape.length)
    if isinstance(shape, Mesh):
        return _convex_hull(str(shape.path), tuple(shape.scale))
    raise TypeError(f"unsupported shape {shape!r}")


def shape_distance(shape_a: Shape, pose_a: np.ndarray, shape_b: Shape, pose_b: np.ndarray) -> float:
    """Signed distance between two shapes at world poses (negative: penetration), as the
    compiled models measure it (meshes by their convex hulls)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    ta = coal.Transform3s(np.asarray(pose_a[:3, :3], dtype=float), np.asarray(pose_a[:3, 3], dtype=float))
    tb = coal.Transform3s(np.asarray(pose_b[:3, :3], dtype=float), np.asarray(pose_b[:3, 3], dtype=float))
    coal.distance(_coal_shape(shape_a), ta, _coal_shape(shape_b), tb, req, res)
    return float(res.min_distance)


@lru_cache(maxsize=256)
def _convex_hull(path: str, scale: tuple[float, float, float]):
    """Convex hull of a mesh file, loaded once per (file, scale)."""
    try:
        bvh = coal.MeshLoader().load(path, np.array(scale, dtype=float))
        bvh.buildConvexHull(True, "Qt")
    except Exception as e:  # coal raises plain RuntimeErrors / ValueErrors for bad files
        raise SmmpError(f"{path}: cannot load mesh: {_mesh_error(str(e))}") from None
    return bvh.convex


def _mesh_error(text: str) -> str:
    """coal's several-line loader message (source file, function, hint) as its gist."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if any(ln.startswith("message:") for ln in lines):
        start = next(i for i, ln in enumerate(lines) if ln.startswith("message:"))
        lines = [ln for ln in lines[start + 1:] if not ln.startswith("Hint:")] or [lines[start][8:].strip()]
    return " ".join(" ".join(lines).split())[:300] or "unreadable"


def check_meshes(tree: KinematicTree) -> None:
    """Load every mesh of ``tree`` now (each once, cached for compiling), so a broken file is
    reported when the problem is read, naming the link, not in the middle of planning."""
    for name, link in tree.links.items():
        for g in link.geometries:
            if isinstance(g.shape, Mesh):
                try:
                    _coal_shape(g.shape)
                except SmmpError as e:
                    raise SmmpError(f"link '{name}' <mesh>: {e}") from None


def _disabled(pairs, tree: KinematicTree, static_names: list[str]) -> set[frozenset[str]]:
    known = set(tree.links) | set(static_names)
    out = set()
    for pair in pairs:
        a, b = pair
        for n in (a, b):
            if n not in known:
                raise SmmpError(f"{tree.name}: disabled collision pair ({a}, {b}): no link or obstacle '{n}'")
        out.add(frozenset((a, b)))
    return out


def _adjacent(tree: KinematicTree) -> set[frozenset[str]]:
    """Link pairs directly connected by a moving joint, seeing through geometry-less links."""
    parent_joint = {j.child: j for j in tree.joints.values()}
    fixed_children: dict[str, list[str]] = {}
    for j in tree.joints.values():
        if j.type == "fixed":
            fixed_children.setdefault(j.parent, []).append(j.child)
    out = set()
    for j in tree.moving_joints():
        up, link = [j.parent], j.parent
        while not tree.links[link].geometries and link in parent_joint and parent_joint[link].type == "fixed":
            link = parent_joint[link].parent
            up.append(link)
        down, todo = [], [j.child]
        while todo:
            link = todo.pop()
            down.append(link)
            if not tree.links[link].geometries:
                todo.extend(fixed_children.get(link, ()))
        out.update(frozenset((a, b)) for a in up for b in down)
    return out


def _collision_pairs(tree, link_joint, owner, statics, disabled, self_collision) -> list[tuple[int, int]]:
    adjacent = _adjacent(tree) if self_collision else set()
    joint_of = [link_joint.get(o, 0) for o in owner]
    pairs = []
    n = len(owner)
    for a in range(n):
        for b in range(a + 1, n):
            oa, ob = owner[a], owner[b]
            if oa == ob or joint_of[a] == joint_of[b] or frozenset((oa, ob)) in disabled:
                continue  # same link, rigidly fixed together (incl. static-static), or disabled
            if oa in statics or ob in statics:
                pairs.append((a, b))
            elif self_collision and frozenset((oa, ob)) not in adjacent:
                pairs.append((a, b))
    return pairs
