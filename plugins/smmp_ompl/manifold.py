"""Waypoints on the chain-constraint manifold ``h_chain(q) = 0`` (numpy only, no OMPL).

OMPL's constrained spaces keep their own states on the manifold to the constraint's
tolerance; the validator then interpolates *linearly* between waypoints, and a chord of a
curved manifold leaves it (second order in the step). These helpers project waypoints back
onto the manifold and insert waypoints where a chord strays too far.
"""

from __future__ import annotations

import numpy as np

#: fractions of a segment at which a chord's chain error is measured
CHORD_PROBES = (0.25, 0.5, 0.75)


def chain_error(akr, q) -> float:
    """Max-abs component of ``h_chain(q)`` (0 for an AKR without a chain constraint)."""
    if akr.chain_dim == 0:
        return 0.0
    return float(np.max(np.abs(akr.chain_residual(q))))


def project(akr, q, tolerance: float = 1e-6, max_steps: int = 8) -> tuple[np.ndarray, bool]:
    """Gauss-Newton (min-norm) steps ``q <- q - J^+ h(q)`` within the joint limits.

    Returns the projected q and whether ``chain_error <= tolerance`` was reached.
    """
    c = akr.compiled
    q = np.asarray(q, dtype=float).copy()
    for _ in range(max_steps + 1):
        h = akr.chain_residual(q)
        if float(np.max(np.abs(h))) <= tolerance:
            return q, True
        J = akr.chain_jacobian(q)
        q = np.clip(q - np.linalg.lstsq(J, h, rcond=None)[0], c.lower, c.upper)
    return q, chain_error(akr, q) <= tolerance


def chord_error(akr, a, b) -> float:
    """Largest chain error of the straight segment ``a -> b`` at :data:`CHORD_PROBES`."""
    return max(chain_error(akr, (1 - s) * a + s * b) for s in CHORD_PROBES)


def densify(akr, W: np.ndarray, tolerance: float, max_waypoints: int = 2000,
            keep_end: bool = True) -> tuple[np.ndarray, float]:
    """Insert projected midpoints until every chord's chain error is at most ``tolerance``.

    The first and (with ``keep_end``) last waypoints are kept exactly. Returns the new
    waypoints and the worst chord error left (above ``tolerance`` only if ``max_waypoints``
    stopped the subdivision).
    """
    out = [W[0]]
    todo = [(W[i], W[i + 1]) for i in range(len(W) - 1)][::-1]
    worst = 0.0
    while todo:
        a, b = todo.pop()
        err = chord_error(akr, a, b)
        if err > tolerance and len(out) + len(todo) < max_waypoints:
            m, _ = project(akr, 0.5 * (a + b))
            todo.extend([(m, b), (a, m)])
            continue
        worst = max(worst, err)
        out.append(b)
    W2 = np.array(out)
    if keep_end:
        W2[-1] = W[-1]
    return W2, worst
