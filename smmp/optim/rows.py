"""Constraint rows of trajectory problems over AKR waypoints, shared by every optimiser.

A trajectory problem's variables ``x`` are some DoFs of ``T`` waypoints (all of them for
the trajopt backend; the base or the arm alone for the baselines). ``full(x)`` maps them
to full ``(T, nq)`` configurations, so one row builder serves both:

* :class:`CollisionSlots`: at a configuration, the ``K`` most critical pairs (of a pair
  mask) within ``d_safe + margin``, as hinge values ``d_safe − sd`` (l1 inequality, value
  ``UNUSED_SLOT`` for an empty slot) and their Jacobian rows over the chosen DoFs;
* :func:`collision_group` at waypoints and :func:`collision_between_group` at points
  ``(1 − a) q_t + a q_{t+1}`` inside segments (a discrete stand-in for a swept volume);
* :func:`chain_group`: ``h_chain(q_t) = 0`` at the given waypoints;
* :func:`dense_hits`: where the validator's dense samples still collide, so that a
  solver can add samples there and solve again.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from smmp.kinematics.collision import distance_rows_many
from smmp.optim.sqp import ConstraintGroup, SparsityPattern
from smmp.validate import colliding_samples, dense_sample_array

UNUSED_SLOT = -1.0  # value of an unused collision slot (an inequality comfortably satisfied)

Full = Callable[[np.ndarray], np.ndarray]  # variables -> (T, nq) waypoints


class CollisionSlots:
    """The ``slots`` most critical collision hinges at one configuration.

    ``dofs`` (default: all) are the columns of the Jacobian rows; ``pairs`` (a boolean mask
    over ``compiled.pair_names``, default: all) selects the pairs that count; ``resting``
    pairs (resting contact) keep no safety distance: their hinge is ``0 − sd``.
    """

    def __init__(self, compiled, d_safe: float, margin: float, slots: int, dofs=None, pairs=None,
                 resting: tuple[int, ...] = ()):
        self.c = compiled
        self.d_safe = float(d_safe)
        self.safe_of_pair = np.full(len(compiled.pair_names), self.d_safe)
        self.safe_of_pair[list(resting)] = 0.0
        self.reach = float(d_safe + margin)
        self.K = int(slots)
        self.dofs = np.arange(compiled.nq) if dofs is None else np.asarray(dofs, dtype=int)
        self.pairs = None if pairs is None else np.asarray(pairs, dtype=bool)

    @property
    def width(self) -> int:
        return len(self.dofs)

    def at(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hinge values ``(K,)`` and Jacobian rows ``(K, len(dofs))`` at ``q``."""
        vals, jac = self.at_many(np.asarray(q, dtype=float)[None])
        return vals[0], jac[0]

    def at_many(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`at` at every row of ``Q`` (m, nq): values ``(m, K)``, rows ``(m, K, len(dofs))``,
        from one batched distance query (:func:`~smmp.kinematics.collision.distance_rows_many`)."""
        m = len(Q)
        vals = np.full((m, self.K), UNUSED_SLOT)
        jac = np.zeros((m, self.K, self.width))
        d, J, ids, rows = distance_rows_many(self.c, Q, self.reach)
        if self.pairs is not None and len(ids):
            keep = self.pairs[ids]
            d, J, ids, rows = d[keep], J[keep], ids[keep], rows[keep]
        if len(d):
            hinge = self.safe_of_pair[ids] - d
            order = np.lexsort((-hinge, rows))  # by configuration, most critical first (stable)
            rows = rows[order]
            first = np.searchsorted(rows, rows, side="left")
            slot = np.arange(len(rows)) - first
            take = slot < self.K
            sel = order[take]
            vals[rows[take], slot[take]] = hinge[sel]
            jac[rows[take], slot[take]] = -J[sel][:, self.dofs]
        return vals, jac


def collision_group(slots: CollisionSlots, T: int, full: Full, waypoints: Sequence[int],
                    weight: float = 1.0) -> ConstraintGroup:
    """Collision hinges at ``waypoints`` (l1 inequality group ``collision``)."""
    m, wps = slots.width, np.asarray(list(waypoints), dtype=int)

    def evaluate(x):
        vals, jac = slots.at_many(full(x)[wps])
        return vals.ravel(), jac

    pattern = SparsityPattern.waypoint_rows(T, m, slots.K, waypoints=wps)
    return ConstraintGroup("collision", "ineq", pattern, evaluate, weight=weight)


def collision_between_group(slots: CollisionSlots, full: Full, seg_t: Sequence[int], seg_a: Sequence[float],
                            weight: float = 1.0) -> ConstraintGroup:
    """Collision hinges at points inside segments: ``(1 − a) q_t + a q_{t+1}``; the Jacobian
    splits as ``(1 − a) ∂sd`` and ``a ∂sd`` over the two waypoints."""
    m = slots.width
    st = np.asarray([int(t) for t in seg_t], dtype=int)
    sa = np.asarray([float(a) for a in seg_a], dtype=float)

    def evaluate(x):
        W = full(x)
        vals, J = slots.at_many((1.0 - sa)[:, None] * W[st] + sa[:, None] * W[st + 1])
        jac = np.empty((len(st), slots.K, 2 * m))
        jac[:, :, :m] = (1.0 - sa)[:, None, None] * J
        jac[:, :, m:] = sa[:, None, None] * J
        return vals.ravel(), jac

    cols = []
    for t in st.tolist():
        cols.extend([np.arange(t * m, (t + 2) * m)] * slots.K)
    return ConstraintGroup("collision_between", "ineq", SparsityPattern.from_rows(cols), evaluate, weight=weight)


def chain_group(akr, T: int, full: Full, waypoints: Sequence[int], weight: float = 1.0) -> ConstraintGroup:
    """The chain constraint ``h_chain(q_t) = 0`` at ``waypoints`` (l1 equality group ``chain``)."""
    wps = [int(t) for t in waypoints]
    n, m = akr.nq, akr.chain_dim

    def evaluate(x):
        vals, jac = akr.chain_terms_many(full(x)[wps])
        return vals.ravel(), jac

    return ConstraintGroup("chain", "eq", SparsityPattern.waypoint_rows(T, n, m, waypoints=wps), evaluate,
                           weight=weight)


def dense_hits(compiled, W: np.ndarray, resolution: float, pairs=None, edge: float = 0.05,
               resting: tuple[int, ...] = ()) -> list[tuple[int, float]]:
    """Segments ``(t, a)`` where the validator's dense samples collide (on ``pairs``, a mask
    over ``compiled.pair_names``; default all; ``resting`` pairs as the validator judges
    them): the median fraction of each colliding run, kept ``edge`` away from the waypoints."""
    hits: dict[int, list[float]] = {}
    ts, Q = dense_sample_array(compiled, W, resolution)
    for i, ids in colliding_samples(compiled, Q, resting):
        tf = ts[i]
        if tf == 0.0 or (pairs is not None and not any(pairs[k] for k in ids)):
            continue
        t = int(np.ceil(tf)) - 1
        hits.setdefault(t, []).append(tf - t)
    return [(t, float(np.clip(np.median(a), edge, 1.0 - edge))) for t, a in hits.items()]
