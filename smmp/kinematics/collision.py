"""Signed distances, witness points and distance Jacobians of a :class:`CompiledModel`.

Hot path of the trajectory optimiser (waypoints x iterations calls) and of IK, so per-pair
Python is kept to the pairs that matter. A numpy broad phase bounds every pair's distance
from below, at many configurations at once (:func:`distance_rows_many`: all waypoints of a
trajectory in one call), by the gap between the two geometries' world-aligned boxes (see
:class:`_BroadPhase`). coal
computes exact distances (one C++ call per candidate pair) only for pairs whose bound is
below the margin, and Python reads only those below it: reading a coal result costs
about as much as computing it (measured: about 130 µs to read 102 results against 25 µs
for the query), which is why we do not read all of them. The Jacobian rows of every close
pair of every configuration are one numpy expression. Collision activation is never
changed, so ``computeCollisions`` always sees every pair.

Conventions (coal): the normal ``n`` points from geometry 1 to geometry 2 of a pair and
``d = n . (p2 - p1)`` (negative when penetrating); points are in world coordinates. The
distance gradient is ``dd/dq = n . (Jp2 - Jp1)`` with ``Jp = J_lin - skew(p - o_joint) J_ang``
from the joint Jacobian (computed from the world-frame ``data.J``, equivalent to
LOCAL_WORLD_ALIGNED point Jacobians); static geometry has Jp = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smmp.kinematics.compile import CompiledModel


@dataclass
class PairDistances:
    """Exact results for a set of collision pairs (indices into ``compiled.pair_names``)."""

    pair_ids: np.ndarray  # (k,)
    distance: np.ndarray  # (k,) signed
    p1: np.ndarray  # (k, 3) witness point on geometry 1 (world)
    p2: np.ndarray  # (k, 3) witness point on geometry 2 (world)
    normal: np.ndarray  # (k, 3) unit, from geometry 1 to geometry 2


class _BroadPhase:
    """Per-model constants of the lower distance bounds (built once per model): each
    geometry's box in its joint's frame (its local bounding box, turned by its placement
    and boxed again), whose world-aligned box at a configuration is ``|R| h`` around its
    centre; a pair is bounded by the gap between the two world-aligned boxes (a static
    geometry's is fixed).

    World-aligned boxes replaced one bounding sphere per moving geometry, which the long
    base box and the tucked arm made loose: on three drawer plans the candidates fell from
    126 thousand to 49 thousand (25 thousand pairs below the margin) and the queries took
    13 % less time, with the same answers (every query of those plans replayed both ways,
    ten times, alternating). A candidate that turns out far costs one coal call (about a
    microsecond) and is never read, and a bound costs numpy time whatever it saves: boxes
    and spheres together (the larger of the two bounds) cut one candidate in a hundred
    more and cost more than they saved.
    """

    def __init__(self, c: CompiledModel):
        gm, model = c.geom_model, c.model
        lo, hi, poses = [], [], []
        for g in gm.geometryObjects:
            shape = g.geometry
            shape.computeLocalAABB()
            lo.append(np.array(shape.aabb_local.min_))
            hi.append(np.array(shape.aabb_local.max_))
            poses.append(g.placement.homogeneous)  # in the parent joint frame (world for static geometry)
        lo, hi, poses = np.array(lo).reshape(-1, 3), np.array(hi).reshape(-1, 3), np.array(poses).reshape(-1, 4, 4)
        # each geometry's box in its joint's frame (the world's for static geometry)
        self.centre_local, self.half_local = _parent_boxes(poses, lo, hi)
        geom_joint = np.array([g.parentJoint for g in gm.geometryObjects], dtype=int)
        # the joints that carry geometry, the universe (0) first when a static geometry is:
        # their placements are all a bound needs, and the universe's is the identity, never read
        self.joints = np.unique(geom_joint)
        self.universe = int(self.joints[0] == 0)  # slots held by the universe: 1 or 0
        slot = np.zeros(model.njoints, dtype=int)
        slot[self.joints] = np.arange(len(self.joints))
        self.geom_slot = slot[geom_joint]
        self.pair_a, self.pair_b = c.pair_geoms[:, 0].copy(), c.pair_geoms[:, 1].copy()
        # support[j, v] = 1 if velocity v moves joint j (rows of the world Jacobian to keep)
        self.support = np.zeros((model.njoints, model.nv))
        for j in range(1, model.njoints):
            for s in model.supports[j]:
                if s > 0:
                    self.support[j, model.joints[s].idx_v] = 1.0
        self._placements_of, self._held = None, []  # see _placements

    def poses(self, c: CompiledModel, Q: np.ndarray) -> np.ndarray:
        """``(m, joints, 4, 4)`` world placements of the geometry-carrying joints at each row of ``Q``.

        The placements are read through references into ``c.data.oMi`` taken once per
        model (forward kinematics updates them in place): indexing ``data.oMi`` costs
        three times as much as reading a held placement."""
        model, data = c.model, c.data
        placements, u = self._placements(data), self.universe
        H = np.empty((len(Q), len(self.joints), 4, 4))
        H[:, :u] = np.eye(4)
        for i, q in enumerate(Q):
            pin.forwardKinematics(model, data, q)
            H[i, u:] = [M.homogeneous for M in placements]
        return H

    def _placements(self, data) -> list:
        """References to the entries of ``data.oMi`` of the moving joints that carry geometry."""
        if self._placements_of is not data:
            self._placements_of, self._held = data, [data.oMi[j] for j in self.joints[self.universe:].tolist()]
        return self._held

    def lower_bounds(self, H: np.ndarray) -> np.ndarray:
        """``(m, pairs)`` lower bounds of every pair's separation at each configuration of
        ``H``: the distance between the two geometries' world-aligned boxes."""
        return np.sqrt(self.squared_gaps(H))

    def squared_gaps(self, H: np.ndarray) -> np.ndarray:
        """:meth:`lower_bounds` squared. The boxes are held coordinate by coordinate, (3, m,
        geometries), so that every step is one numpy operation over all pairs, static and
        self alike, and the sum over the coordinates adds three contiguous planes: 47 µs for
        eight IK seeds on the drawer against 75 µs with the coordinates last and static and
        self pairs apart."""
        R = H[:, self.geom_slot, :3, :3]  # (m, geoms, 3, 3)
        centres = np.einsum("mgij,gj->img", R, self.centre_local)
        centres += np.moveaxis(H[..., :3, 3][:, self.geom_slot], 2, 0)
        half = np.einsum("mgij,gj->img", np.abs(R), self.half_local)
        a, b = self.pair_a, self.pair_b
        gap = np.abs(centres[..., a] - centres[..., b])
        gap -= half[..., a]
        gap -= half[..., b]
        np.maximum(gap, 0.0, out=gap)
        gap *= gap
        return gap[0] + gap[1] + gap[2]

    def candidates(self, H: np.ndarray, margin: float, among: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, pairs)``: every (configuration, pair) whose lower bound is below ``margin``,
        configurations in order, pairs ascending within each; only pairs ``among`` (a bool
        mask over the pairs, or one per configuration) when given. The bounds are bounds of
        the distance between separated shapes, not of a penetration depth: a pair closer
        than a negative margin is any pair in contact."""
        below = self.squared_gaps(H) < (max(margin, 0.0) + 1e-9) ** 2
        return np.nonzero(below if among is None else below & among)


def _parent_boxes(poses, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """Centres and half extents of the axis-aligned boxes (in each placement's parent
    frame) around local boxes [lo, hi]."""
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    R = poses[:, :3, :3]
    return np.einsum("gij,gj->gi", R, centre) + poses[:, :3, 3], np.einsum("gij,gj->gi", np.abs(R), half)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product (np.cross is several times slower on small arrays)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _broadphase(c: CompiledModel) -> _BroadPhase:
    bp = c.cache.get("broadphase")
    if bp is None:
        bp = c.cache["broadphase"] = _BroadPhase(c)
    return bp


def _exact(c: CompiledModel, ids) -> PairDistances:
    """coal distances for ``ids``; geometry placements must be up to date."""
    gm, gd = c.geom_model, c.geom_data
    d, p1, p2, n = [], [], [], []
    for pid in ids.tolist():
        r = pin.computeDistance(gm, gd, pid)
        d.append(r.min_distance)
        p1.append(r.getNearestPoint1())
        p2.append(r.getNearestPoint2())
        n.append(r.normal)
    k = len(d)
    return PairDistances(ids, np.array(d, dtype=float), np.array(p1).reshape(k, 3),
                         np.array(p2).reshape(k, 3), np.array(n).reshape(k, 3))


def _place(c: CompiledModel, q) -> None:
    """FK, joint Jacobians and geometry placements at ``q``."""
    pin.computeJointJacobians(c.model, c.data, np.asarray(q, dtype=float))
    pin.updateGeometryPlacements(c.model, c.data, c.geom_model, c.geom_data)


def pair_distances(c: CompiledModel, q, pair_ids=None) -> PairDistances:
    """Exact signed distances with witness points and normals (all active pairs by default)."""
    _place(c, q)
    ids = np.arange(len(c.pair_names)) if pair_ids is None else np.asarray(pair_ids, dtype=int).reshape(-1)
    return _exact(c, ids)


def _close(c: CompiledModel, Q: np.ndarray, margin: float,
           among: np.ndarray | None = None) -> tuple[np.ndarray, PairDistances, np.ndarray]:
    """``(rows, pairs, J)``: every pair below ``margin`` at every row of ``Q`` (its row of
    ``Q`` in ``rows``, rows in order, pairs ascending within a row) and its Jacobian row;
    only pairs ``among`` when given (see :meth:`_BroadPhase.candidates`).

    The broad phase bounds every pair at every configuration at once (numpy); coal then
    computes (C++, one call per candidate) and Python reads only the candidates, witness
    points only of the pairs below the margin; the Jacobian rows are one numpy expression
    over all of them (:func:`_jacobian_rows`).
    """
    bp = _broadphase(c)
    rows, pairs = bp.candidates(bp.poses(c, Q), margin, among)
    if len(rows) == 0:
        return np.zeros(0, dtype=int), _empty(), np.zeros((0, c.nq))
    model, data, gm, gd = c.model, c.data, c.geom_model, c.geom_data
    if len(Q) == 1:
        starts, stops = [0], [len(rows)]
    else:
        cuts = (np.flatnonzero(rows[1:] != rows[:-1]) + 1).tolist()
        starts, stops = [0, *cuts], [*cuts, len(rows)]
    pair_list = pairs.tolist()
    # witness points and normals are copied out at once: coal hands out views of its
    # result, which the next configuration's query of the same pair overwrites
    P1, P2, N = np.empty((len(rows), 3)), np.empty((len(rows), 3)), np.empty((len(rows), 3))
    which, ids, dist, jacobians, configs = [], [], [], [], []
    for a, b in zip(starts, stops):
        i = int(rows[a])
        pin.computeJointJacobians(model, data, Q[i])  # FK too; the Jacobian rows need data.J
        pin.updateGeometryPlacements(model, data, gm, gd)
        before = len(ids)
        for k in pair_list[a:b]:
            r = pin.computeDistance(gm, gd, k)
            d = r.min_distance
            if d < margin:
                j = len(ids)
                ids.append(k)
                dist.append(d)
                P1[j] = r.getNearestPoint1()
                P2[j] = r.getNearestPoint2()
                N[j] = r.normal
        if len(ids) > before:
            which.extend([len(jacobians)] * (len(ids) - before))
            jacobians.append(data.J.reshape(6, model.nv).copy())  # eigenpy returns a vector when nv == 1
            configs.append(i)
    m = len(ids)
    res = PairDistances(np.array(ids, dtype=int), np.array(dist, dtype=float), P1[:m], P2[:m], N[:m])
    if m == 0:
        return np.zeros(0, dtype=int), res, np.zeros((0, c.nq))
    which = np.array(which)
    J = jacobians[0] if len(jacobians) == 1 else np.array(jacobians)[which]  # (6, nv) or (m, 6, nv)
    J = _jacobian_rows(_broadphase(c), c.pair_joints[res.pair_ids], J, res)
    return np.array(configs)[which], res, J


def close_pairs(c: CompiledModel, q, margin: float) -> PairDistances:
    """Exact results for exactly the pairs with signed distance below ``margin`` (broad
    phase, then coal on the candidates only; see :func:`_close`). Afterwards the joint
    Jacobians in ``c.data`` are those at ``q`` whenever a pair is returned."""
    return _close(c, np.asarray(q, dtype=float).reshape(1, -1), margin)[1]


def _empty() -> PairDistances:
    z = np.zeros((0, 3))
    return PairDistances(np.zeros(0, dtype=int), np.zeros(0), z, z.copy(), z.copy())


def _jacobian_rows(bp: _BroadPhase, joints: np.ndarray, J: np.ndarray, res: PairDistances) -> np.ndarray:
    """Gradient rows of the distances in ``res``: ``joints`` (k, 2) carry the two
    geometries of each pair, ``J`` (6, nv) or (k, 6, nv) is the world-frame joint
    Jacobian ``data.J`` at each row's configuration.

    A point ``p`` moved by joint ``j`` has ``Jp = (J_lin + J_ang x p)`` on the columns
    supporting ``j``, so a row is ``(n . J_lin + (p x n) . J_ang) * support[j]``; universe
    geometry has zero support.
    """
    n = res.normal
    if J.ndim == 2:
        lin, a2, a1 = n @ J[:3], _cross(res.p2, n) @ J[3:], _cross(res.p1, n) @ J[3:]
    else:
        lin = np.einsum("ki,kij->kj", n, J[:, :3])
        a2 = np.einsum("ki,kij->kj", _cross(res.p2, n), J[:, 3:])
        a1 = np.einsum("ki,kij->kj", _cross(res.p1, n), J[:, 3:])
    return (lin + a2) * bp.support[joints[:, 1]] - (lin + a1) * bp.support[joints[:, 0]]


def distance_jacobian(c: CompiledModel, res: PairDistances) -> np.ndarray:
    """(k, nq) gradients of the distances in ``res``; the joint Jacobians in ``c.data``
    must be those at the configuration of ``res`` (see :func:`_jacobian_rows`)."""
    if len(res.pair_ids) == 0:
        return np.zeros((0, c.nq))
    return _jacobian_rows(_broadphase(c), c.pair_joints[res.pair_ids], c.data.J.reshape(6, c.model.nv), res)


def distance_rows(c: CompiledModel, q, margin: float):
    """``(d, J, pair_ids)`` for the pairs closer than ``margin``: d (k,), J (k, nq), ids (k,)."""
    _, res, J = _close(c, np.asarray(q, dtype=float).reshape(1, -1), margin)
    return res.distance, J, res.pair_ids


def distance_rows_many(c: CompiledModel, Q, margin: float, among: np.ndarray | None = None):
    """:func:`distance_rows` at every row of ``Q`` (m, nq) in one call: ``(d, J, pair_ids,
    rows)``, each entry's row of ``Q`` in ``rows`` (rows in order, pairs ascending within
    one); only pairs ``among`` (a bool mask over the pairs, or one row of it per
    configuration) when given. The broad phase runs once for all of them and the Jacobian
    rows are one numpy expression, so this is much cheaper than ``m`` single calls."""
    rows, res, J = _close(c, np.asarray(Q, dtype=float).reshape(-1, c.nq), margin, among)
    return res.distance, J, res.pair_ids, rows
