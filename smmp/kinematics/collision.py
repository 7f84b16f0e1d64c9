"""Signed distances, witness points and distance Jacobians of a :class:`CompiledModel`.

Hot path of the trajectory optimiser (waypoints x iterations calls), so per-pair Python is
kept to the pairs that matter: a numpy broad phase bounds every pair's distance from below
(bounding sphere of each moving geometry vs the world-aligned bounding box of each static
geometry, or vs the other moving geometry's sphere), and coal computes exact distances only
for pairs whose bound is below the margin (one ``computeDistances`` call with just those
pairs active; activation is restored afterwards, so ``computeCollisions`` sees all pairs). Reading a coal result from Python costs about as much as
computing it (measured here: about 130 µs to read 102 results against 25 µs for the query),
which is why we do not read all of them.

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
    """Per-model constants for the lower distance bounds and Jacobian masks (built once)."""

    def __init__(self, c: CompiledModel):
        gm, model = c.geom_model, c.model
        centres, radii, lo, hi, poses = [], [], [], [], []
        for g in gm.geometryObjects:
            shape = g.geometry
            shape.computeLocalAABB()
            a, b = np.array(shape.aabb_local.min_), np.array(shape.aabb_local.max_)
            M = g.placement.homogeneous  # in the parent joint frame (world for static geometry)
            centres.append(M[:3, :3] @ ((a + b) / 2) + M[:3, 3])
            radii.append(np.linalg.norm(b - a) / 2)
            lo.append(a)
            hi.append(b)
            poses.append(M)
        radii = np.array(radii)
        lo, hi, poses = np.array(lo).reshape(-1, 3), np.array(hi).reshape(-1, 3), np.array(poses).reshape(-1, 4, 4)
        self.geom_joint = np.array([g.parentJoint for g in gm.geometryObjects], dtype=int)
        self.centre_local = np.array(centres).reshape(-1, 3, 1)
        pg = c.pair_geoms
        static = self.geom_joint[pg[:, 1]] == 0
        self.static_pairs, self.self_pairs = np.nonzero(static)[0], np.nonzero(~static)[0]
        sg = pg[self.static_pairs]
        self.s_moving = sg[:, 0]
        world_lo, world_hi = _world_aabb(poses, lo, hi)  # static geometry is placed in the world
        self.s_lo, self.s_hi, self.s_r = world_lo[sg[:, 1]], world_hi[sg[:, 1]], radii[sg[:, 0]]
        mg = pg[self.self_pairs]
        self.m_a, self.m_b, self.m_r = mg[:, 0], mg[:, 1], radii[mg[:, 0]] + radii[mg[:, 1]]
        self.npairs = len(pg)
        self.all_active = np.zeros((gm.ngeoms, gm.ngeoms), dtype=bool)
        self.all_active[pg[:, 0], pg[:, 1]] = True
        # support[j, v] = 1 if velocity v moves joint j (rows of the world Jacobian to keep)
        self.support = np.zeros((model.njoints, model.nv))
        for j in range(1, model.njoints):
            for s in model.supports[j]:
                if s > 0:
                    self.support[j, model.joints[s].idx_v] = 1.0

    def lower_bounds(self, c: CompiledModel) -> np.ndarray:
        """A lower bound on each pair's distance, given the current ``c.data.oMi``."""
        H = np.array([M.homogeneous for M in c.data.oMi.tolist()])[self.geom_joint]
        centres = (H[:, :3, :3] @ self.centre_local)[:, :, 0] + H[:, :3, 3]
        lb = np.empty(self.npairs)
        if len(self.static_pairs):
            p = centres[self.s_moving]
            gap = np.maximum(self.s_lo - p, 0.0) + np.maximum(p - self.s_hi, 0.0)
            lb[self.static_pairs] = np.sqrt(np.einsum("ki,ki->k", gap, gap)) - self.s_r
        if len(self.self_pairs):
            dc = centres[self.m_a] - centres[self.m_b]
            lb[self.self_pairs] = np.sqrt(np.einsum("ki,ki->k", dc, dc)) - self.m_r
        return lb


def _world_aabb(poses, lo, hi):
    """Axis-aligned boxes (in the placement's parent frame) around local boxes [lo, hi]."""
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    R = poses[:, :3, :3]
    c = np.einsum("gij,gj->gi", R, centre) + poses[:, :3, 3]
    h = np.einsum("gij,gj->gi", np.abs(R), half)
    return c - h, c + h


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


def close_pairs(c: CompiledModel, q, margin: float) -> PairDistances:
    """Exact results for exactly the pairs with signed distance below ``margin``.

    Only broad-phase candidates are computed (coal, in one C++ call, by activating just
    those pairs for the call) and read; witness points only for pairs below the margin.
    """
    q = np.asarray(q, dtype=float)
    model, data, gm, gd = c.model, c.data, c.geom_model, c.geom_data
    pin.computeJointJacobians(model, data, q)  # FK too; the Jacobian rows need data.J
    bp = _broadphase(c)
    cand = np.nonzero(bp.lower_bounds(c) < margin)[0]
    if len(cand) == 0:
        return _empty()
    active = np.zeros((gm.ngeoms, gm.ngeoms), dtype=bool)
    pg = c.pair_geoms[cand]
    active[pg[:, 0], pg[:, 1]] = True
    gd.setActiveCollisionPairs(gm, active, True)
    try:
        pin.computeDistances(model, data, gm, gd, q)
    finally:
        gd.setActiveCollisionPairs(gm, bp.all_active, True)
    results = gd.distanceResults
    ids, dist, p1, p2, n = [], [], [], [], []
    for k in cand.tolist():
        r = results[k]
        d = r.min_distance
        if d < margin:
            ids.append(k)
            dist.append(d)
            p1.append(r.getNearestPoint1())
            p2.append(r.getNearestPoint2())
            n.append(r.normal)
    m = len(ids)
    return PairDistances(np.array(ids, dtype=int), np.array(dist, dtype=float), np.array(p1).reshape(m, 3),
                         np.array(p2).reshape(m, 3), np.array(n).reshape(m, 3))


def _empty() -> PairDistances:
    z = np.zeros((0, 3))
    return PairDistances(np.zeros(0, dtype=int), np.zeros(0), z, z.copy(), z.copy())


def distance_jacobian(c: CompiledModel, res: PairDistances) -> np.ndarray:
    """(k, nq) gradients of the distances in ``res``; joint Jacobians must be current.

    With the world-frame joint Jacobian ``data.J`` (one read), a point ``p`` moved by joint
    ``j`` has ``Jp = (J_lin + J_ang x p)`` on the columns supporting ``j``, so a row is
    ``(n . J_lin + (p x n) . J_ang) * support[j]``; universe geometry has zero support.
    """
    if len(res.pair_ids) == 0:
        return np.zeros((0, c.nq))
    support = _broadphase(c).support
    J = c.data.J.reshape(6, c.model.nv)  # eigenpy returns a vector when nv == 1
    joints = c.pair_joints[res.pair_ids]
    n = res.normal
    lin = n @ J[:3]
    r2 = (lin + _cross(res.p2, n) @ J[3:]) * support[joints[:, 1]]
    r1 = (lin + _cross(res.p1, n) @ J[3:]) * support[joints[:, 0]]
    return r2 - r1


def distance_rows(c: CompiledModel, q, margin: float):
    """``(d, J, pair_ids)`` for the pairs closer than ``margin``: d (k,), J (k, nq), ids (k,)."""
    res = close_pairs(c, q, margin)
    return res.distance, distance_jacobian(c, res), res.pair_ids
