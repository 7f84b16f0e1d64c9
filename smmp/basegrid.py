"""2-D occupancy grid of the mobile base, A*, path shortcutting and reachability.

Shared by the A* trajectory initialiser (paper appendix "Trajectory Initialization"),
plan refinement (base reachability between key configurations) and the baselines.

Conventions
-----------
* Cell ``(i, j)`` covers ``[lower + (i, j)·res, lower + (i+1, j+1)·res)``; ``i`` indexes x,
  ``j`` indexes y. A cell is blocked iff the caller's predicate says so **at the cell
  centre**; to be conservative about the whole cell, inflate by half a cell diagonal
  (``res/√2``) in the predicate.
* Motion is 8-connected with step costs ``res`` and ``√2·res``; a diagonal step is only
  allowed when both orthogonal neighbours are free (no squeezing between two blocked
  corners). Under that rule two cells are connected iff they are 4-connected, which is
  what the component cache uses.
* A start or goal that lies in a blocked cell (or outside the grid) is snapped to the
  nearest free cell centre within ``snap_radius`` metres (Euclidean distance from the
  point to the cell centre; ties go to the lowest cell index). The path still begins and
  ends at the exact start and goal points; :class:`BasePath` says whether snapping
  happened. Nothing within the radius → no path (``None``) / not reachable.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Sequence

import numpy as np

__all__ = [
    "Box2D",
    "Disc2D",
    "OccupancyGrid",
    "BasePath",
    "blocked_predicate",
    "circumradius",
    "astar",
    "segment_free",
    "shortcut_path",
    "resample_path",
    "path_length",
]

BlockedFn = Callable[[np.ndarray], np.ndarray]

_SQRT2 = math.sqrt(2.0)


# --------------------------------------------------------------------------------------
# Shapes and the predicate helper
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Box2D:
    """A rectangle: centre, half extents and yaw (rad)."""

    center: tuple[float, float]
    half_extents: tuple[float, float]
    yaw: float = 0.0


@dataclass(frozen=True)
class Disc2D:
    """A disc: centre and radius."""

    center: tuple[float, float]
    radius: float


def circumradius(half_extents: Sequence[float]) -> float:
    """Radius of the smallest disc around a centred box (for a yaw-independent footprint)."""
    return float(math.hypot(*half_extents))


def _rot(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _point_box_distance(p: np.ndarray, box: Box2D) -> np.ndarray:
    """Signed distance from points (k, 2) to a box (negative inside)."""
    local = (p - np.asarray(box.center, float)) @ _rot(box.yaw)  # rows: R^T (p - c)
    q = np.abs(local) - np.asarray(box.half_extents, float)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(np.max(q, axis=1), 0.0)
    return outside + inside


_SIGNS = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], float)


def _box_corners(center: np.ndarray, half: np.ndarray, yaw: float) -> np.ndarray:
    """Corners (k, 4, 2) of boxes with centres (k, 2)."""
    local = _SIGNS * half
    return center[:, None, :] + local @ _rot(yaw).T


def _boxes_overlap(centers: np.ndarray, half: np.ndarray, yaw: float, box: Box2D) -> np.ndarray:
    """Separating-axis test: footprint boxes (k centres, one shape) vs one box."""
    ca = _box_corners(centers, half, yaw)
    cb = _box_corners(np.asarray(box.center, float)[None], np.asarray(box.half_extents, float), box.yaw)[0]
    overlap = np.ones(len(centers), bool)
    for ang in (yaw, yaw + math.pi / 2, box.yaw, box.yaw + math.pi / 2):
        axis = np.array([math.cos(ang), math.sin(ang)])
        pa = ca @ axis
        pb = cb @ axis
        overlap &= (pa.max(axis=1) >= pb.min()) & (pb.max() >= pa.min(axis=1))
    return overlap


def _box_box_distance(centers: np.ndarray, half: np.ndarray, yaw: float, box: Box2D) -> np.ndarray:
    """Distance between footprint boxes (k) and a box; 0 when they overlap."""
    ca = _box_corners(centers, half, yaw)  # k,4,2
    k = len(centers)
    d_a = _point_box_distance(ca.reshape(-1, 2), box).reshape(k, 4).min(axis=1)
    cb = _box_corners(np.asarray(box.center, float)[None], np.asarray(box.half_extents, float), box.yaw)[0]
    d_b = np.full(k, np.inf)
    R = _rot(yaw)
    for corner in cb:  # distance from each obstacle corner to every footprint box
        local = (corner[None, :] - centers) @ R
        q = np.abs(local) - half
        d_b = np.minimum(d_b, np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0))
    d = np.maximum(np.minimum(d_a, d_b), 0.0)
    d[_boxes_overlap(centers, half, yaw, box)] = 0.0
    return d


def blocked_predicate(
    obstacles: Sequence[Box2D | Disc2D],
    footprint: float | Box2D = 0.0,
    inflation: float = 0.0,
) -> BlockedFn:
    """Build ``is_blocked(xy: (k, 2)) -> (k,) bool`` for a base footprint among 2-D obstacles.

    ``footprint`` is either a radius (a disc footprint; use :func:`circumradius` of the
    base box for a yaw-independent, conservative footprint) or a :class:`Box2D` whose
    ``center`` is the footprint's offset from the base origin and ``yaw`` its fixed
    orientation (an exact Minkowski test for a base that keeps that yaw). ``inflation``
    is an extra safety margin added all round (the footprint is Minkowski-grown by a disc
    of that radius). A point is blocked when the footprint placed there comes closer than
    ``inflation`` to (or overlaps) any obstacle.
    """
    obstacles = list(obstacles)
    for o in obstacles:
        if not isinstance(o, (Box2D, Disc2D)):
            raise TypeError(f"blocked_predicate: unsupported obstacle {o!r}")
    if inflation < 0:
        raise ValueError("blocked_predicate: inflation must be >= 0")

    if isinstance(footprint, Box2D):
        off = np.asarray(footprint.center, float)
        half = np.asarray(footprint.half_extents, float)
        fyaw = float(footprint.yaw)

        reach = circumradius(half) + inflation  # beyond this plus an obstacle's own radius: no contact
        spans = [(np.asarray(o.center, float), o.radius if isinstance(o, Disc2D) else circumradius(o.half_extents))
                 for o in obstacles]

        def is_blocked(xy: np.ndarray) -> np.ndarray:
            xy = np.asarray(xy, float).reshape(-1, 2)
            centers = xy + off
            out = np.zeros(len(xy), bool)
            for o, (oc, radius) in zip(obstacles, spans):
                # broad phase: only the footprints within reach of the obstacle's bounding disc
                near = np.flatnonzero(np.sum((centers - oc) ** 2, axis=1) <= (reach + radius) ** 2)
                if len(near) == 0:
                    continue
                c = centers[near]
                if isinstance(o, Disc2D):
                    box = Box2D(tuple(np.zeros(2)), tuple(half), fyaw)
                    hit = _point_box_distance(oc[None] - c, box) < o.radius + inflation
                elif inflation > 0:
                    hit = _box_box_distance(c, half, fyaw, o) < inflation
                else:
                    hit = _boxes_overlap(c, half, fyaw, o)
                out[near] |= hit
            return out

        return is_blocked

    radius = float(footprint)
    if radius < 0:
        raise ValueError("blocked_predicate: footprint radius must be >= 0")
    grow = radius + inflation

    def is_blocked(xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, float).reshape(-1, 2)
        out = np.zeros(len(xy), bool)
        for o in obstacles:
            if isinstance(o, Disc2D):
                d = np.linalg.norm(xy - np.asarray(o.center, float), axis=1) - o.radius
            else:
                d = _point_box_distance(xy, o)
            out |= d < grow if grow > 0 else d <= 0
        return out

    return is_blocked


# --------------------------------------------------------------------------------------
# The grid
# --------------------------------------------------------------------------------------


@dataclass
class OccupancyGrid:
    """Blocked cells of a rectangular arena. Build with :meth:`from_predicate`."""

    lower: np.ndarray  # (2,) world coordinates of the grid's lower corner
    resolution: float
    blocked: np.ndarray  # (nx, ny) bool
    _labels: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def from_predicate(
        cls,
        lower: Sequence[float],
        upper: Sequence[float],
        is_blocked: BlockedFn,
        resolution: float = 0.15,
    ) -> "OccupancyGrid":
        """Evaluate ``is_blocked`` once on all cell centres (one vectorised call).

        The default resolution is the authors' 0.15 m (docs/reference-setup.md). The grid covers
        ``[lower, upper]`` with ``ceil((upper − lower) / resolution)`` cells per axis.
        """
        lower = np.asarray(lower, float).reshape(2)
        upper = np.asarray(upper, float).reshape(2)
        if not resolution > 0:
            raise ValueError("OccupancyGrid: resolution must be > 0")
        if np.any(upper <= lower):
            raise ValueError("OccupancyGrid: upper must exceed lower on both axes")
        shape = np.maximum(np.ceil((upper - lower) / resolution - 1e-9).astype(int), 1)
        ii, jj = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
        centres = lower + (np.stack([ii.ravel(), jj.ravel()], 1) + 0.5) * resolution
        b = np.asarray(is_blocked(centres))
        if b.shape != (centres.shape[0],):
            raise ValueError(
                f"OccupancyGrid: is_blocked returned shape {b.shape}, expected ({centres.shape[0]},)"
            )
        return cls(lower=lower, resolution=float(resolution), blocked=b.astype(bool).reshape(tuple(shape)))

    # ---- geometry ------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.blocked.shape)

    @property
    def upper(self) -> np.ndarray:
        return self.lower + np.asarray(self.shape) * self.resolution

    def cell_of(self, xy) -> np.ndarray:
        """Integer cell indices of points (k, 2) (may lie outside the grid)."""
        xy = np.asarray(xy, float)
        return np.floor((xy - self.lower) / self.resolution).astype(np.int64)

    def centre_of(self, cells) -> np.ndarray:
        """World coordinates of cell centres."""
        return self.lower + (np.asarray(cells, float) + 0.5) * self.resolution

    def inside(self, cells) -> np.ndarray:
        cells = np.asarray(cells)
        return np.all((cells >= 0) & (cells < np.asarray(self.shape)), axis=-1)

    def is_free(self, xy) -> np.ndarray:
        """Free-cell test for points (k, 2) (outside the grid counts as blocked)."""
        xy = np.atleast_2d(np.asarray(xy, float))
        cells = self.cell_of(xy)
        ok = self.inside(cells)
        out = np.zeros(len(xy), bool)
        c = cells[ok]
        out[ok] = ~self.blocked[c[:, 0], c[:, 1]]
        return out

    def snap(self, xy, snap_radius: float) -> tuple[tuple[int, int] | None, bool]:
        """Cell for a start/goal point: its own cell if free, else the nearest free cell
        centre within ``snap_radius`` (see the module docstring). Returns
        ``(cell or None, snapped)``."""
        xy = np.asarray(xy, float).reshape(1, 2)
        c = self.cell_of(xy[0])
        if self.inside(c) and not self.blocked[c[0], c[1]]:  # the common case, without the window
            return (int(c[0]), int(c[1])), False
        cells, found, snapped = self.snap_many(xy, snap_radius)
        if not found[0]:
            return None, True
        return (int(cells[0, 0]), int(cells[0, 1])), bool(snapped[0])

    def snap_many(self, xy, snap_radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`snap` of each of ``xy`` (k, 2) at once: cells (k, 2), whether one was
        found (k,) and whether it was snapped (k,). Of equally near cells the lowest index
        (row, then column) is taken."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        own = self.cell_of(xy)
        cells, snapped = own.copy(), ~self.is_free(xy)
        found = ~snapped
        if not np.any(snapped):
            return cells, found, snapped
        r = int(math.ceil(snap_radius / self.resolution)) + 1
        span = np.arange(-r, r + 1)
        offsets = np.stack(np.meshgrid(span, span, indexing="ij"), -1).reshape(-1, 2)  # rows, then columns
        idx = np.flatnonzero(snapped)
        cand = own[idx, None, :] + offsets[None]  # (m, window, 2), each row's cells in index order
        ok = self.inside(cand)
        safe = np.where(ok[..., None], cand, 0)
        ok &= ~self.blocked[safe[..., 0], safe[..., 1]]
        d = np.linalg.norm(self.centre_of(cand) - xy[idx, None, :], axis=2)
        ok &= d <= snap_radius + 1e-12
        best = np.argmin(np.where(ok, d, np.inf), axis=1)  # the first of equals: the lowest index
        hit = ok[np.arange(len(idx)), best]
        cells[idx] = cand[np.arange(len(idx)), best]
        found[idx] = hit
        return cells, found, snapped

    # ---- connectivity ----------------------------------------------------------------

    @property
    def labels(self) -> np.ndarray:
        """Connected-component label of every cell (0 = blocked), computed once."""
        if self._labels is None:
            from scipy.ndimage import label

            structure = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]])  # 4-connectivity, see module doc
            self._labels, _ = label(~self.blocked, structure=structure)
        return self._labels

    def reachable(self, a, b, snap_radius: float = 0.3) -> bool:
        """Whether A* would find a base path from ``a`` to ``b`` (after snapping), in O(1)
        once the component labels exist. Cheap enough for many key-configuration pairs."""
        ca, _ = self.snap(a, snap_radius)
        cb, _ = self.snap(b, snap_radius)
        if ca is None or cb is None:
            return False
        lab = self.labels
        return bool(lab[ca] == lab[cb])

    def reachable_many(self, a, xy, snap_radius: float = 0.3) -> np.ndarray:
        """``(k,)`` bool: :meth:`reachable` from ``a`` to each of ``xy`` (k, 2), at once."""
        ca, _ = self.snap(a, snap_radius)
        xy = np.asarray(xy, float).reshape(-1, 2)
        if ca is None:
            return np.zeros(len(xy), bool)
        cells, found, _ = self.snap_many(xy, snap_radius)
        lab = self.labels
        out = np.zeros(len(xy), bool)
        out[found] = lab[cells[found, 0], cells[found, 1]] == lab[ca]
        return out


# --------------------------------------------------------------------------------------
# A*, shortcutting, resampling
# --------------------------------------------------------------------------------------


@dataclass
class BasePath:
    """A base path in world coordinates.

    ``points`` (k, 2) start at the exact start and end at the exact goal; in between are
    the centres of the grid cells on the path (after shortcutting, only the corners kept).
    ``cells`` is the raw A* cell sequence (before shortcutting). ``length`` is the length
    of ``points`` in metres.
    """

    points: np.ndarray
    cells: np.ndarray
    length: float
    start_snapped: bool
    goal_snapped: bool
    expanded: int


_NEIGHBOURS = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
               (1, 1, _SQRT2), (1, -1, _SQRT2), (-1, 1, _SQRT2), (-1, -1, _SQRT2)]


def _astar_cells(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int]):
    """Cell path from ``start`` to ``goal`` (both free) or None; heapq A*, Euclidean
    heuristic, 8-connected without corner cutting. Deterministic tie-breaking."""
    nx, ny = blocked.shape
    # pad with a blocked border so neighbour lookups need no bounds checks
    pad = np.ones((nx + 2, ny + 2), bool)
    pad[1:-1, 1:-1] = blocked
    W = ny + 2
    free = (~pad).ravel().tolist()
    s = (start[0] + 1) * W + start[1] + 1
    g = (goal[0] + 1) * W + goal[1] + 1
    gx, gy = divmod(g, W)
    moves = [(di * W + dj, di * W, dj, cost) for di, dj, cost in _NEIGHBOURS]
    INF = math.inf
    dist = {s: 0.0}
    parent = {s: -1}
    closed = set()
    heap = [(0.0, 0, s)]
    counter = 1
    expanded = 0
    hypot = math.hypot
    while heap:
        f, _, u = heapq.heappop(heap)
        if u in closed:
            continue
        if u == g:
            break
        closed.add(u)
        expanded += 1
        du = dist[u]
        for off, oi, oj, cost in moves:
            v = u + off
            if not free[v] or v in closed:
                continue
            if oi and oj and not (free[u + oi] and free[u + oj]):
                continue  # no corner cutting
            nd = du + cost
            if nd < dist.get(v, INF):
                dist[v] = nd
                parent[v] = u
                vx, vy = divmod(v, W)
                heapq.heappush(heap, (nd + hypot(vx - gx, vy - gy), counter, v))
                counter += 1
    else:
        return None, expanded
    if g not in parent:
        return None, expanded
    path = []
    v = g
    while v != -1:
        path.append(divmod(v, W))
        v = parent[v]
    path.reverse()
    return np.array(path, np.int64) - 1, expanded


def segment_free(grid: OccupancyGrid, a, b) -> bool:
    """Whether the straight segment ``a→b`` (world points) touches only free cells.

    Exact up to a 1e-9 jitter: every cell the closed segment touches is tested (each
    piece between two grid-line crossings, and all cells around each crossing, so both
    cells at a grid-corner crossing count). Points outside the grid count as blocked.
    """
    res = grid.resolution
    lx, ly = grid.lower
    ax_, ay_ = (float(a[0]) - lx) / res, (float(a[1]) - ly) / res  # grid units
    bx_, by_ = (float(b[0]) - lx) / res, (float(b[1]) - ly) / res
    dx, dy = bx_ - ax_, by_ - ay_
    parts = [np.array([0.0, 1.0])]
    if abs(dx) > 1e-12:
        k = np.arange(math.ceil(min(ax_, bx_)), math.floor(max(ax_, bx_)) + 1)
        parts.append((k - ax_) / dx)
    if abs(dy) > 1e-12:
        k = np.arange(math.ceil(min(ay_, by_)), math.floor(max(ay_, by_)) + 1)
        parts.append((k - ay_) / dy)
    t = np.concatenate(parts)
    t.sort()
    tm = 0.5 * (t[1:] + t[:-1])
    e = 1e-9
    px = np.concatenate([ax_ + tm * dx, np.repeat(ax_ + t * dx, 4) + np.tile([e, e, -e, -e], t.size)])
    py = np.concatenate([ay_ + tm * dy, np.repeat(ay_ + t * dy, 4) + np.tile([e, -e, e, -e], t.size)])
    i = np.floor(px).astype(np.int64)
    j = np.floor(py).astype(np.int64)
    nx, ny = grid.blocked.shape
    if i.min() < 0 or j.min() < 0 or i.max() >= nx or j.max() >= ny:
        return False
    return not bool(grid.blocked[i, j].any())


def shortcut_path(grid: OccupancyGrid, points: np.ndarray) -> np.ndarray:
    """Greedy line-of-sight shortcutting: from each kept point, jump to the farthest
    later point visible from it (a segment through free cells only). Keeps the first and
    last points. Deterministic."""
    points = np.asarray(points, float)
    if len(points) <= 2:
        return points.copy()
    # collinear interior points never need a visibility test of their own: keep turns only
    d = np.diff(points, axis=0)
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    dots = np.einsum("ij,ij->i", d[:-1], d[1:])
    turn = (np.abs(cross) > 1e-12) | (dots <= 0)
    points = points[np.concatenate([[True], turn, [True]])]
    out = [points[0]]
    i = 0
    n = len(points)
    while i < n - 1:
        j = n - 1
        # farthest visible point; scan down from the end (paths are short after A*)
        while j > i + 1 and not segment_free(grid, points[i], points[j]):
            j -= 1
        out.append(points[j])
        i = j
    return np.array(out)


def path_length(points: np.ndarray) -> float:
    points = np.asarray(points, float)
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1))) if len(points) > 1 else 0.0


def resample_path(points: np.ndarray, T: int) -> np.ndarray:
    """``T`` points equally spaced by arc length along the polyline ``points`` (first and
    last kept exactly). A zero-length path gives ``T`` copies of its point."""
    points = np.asarray(points, float)
    if T < 2:
        raise ValueError("resample_path: T must be >= 2")
    if len(points) == 1:
        return np.repeat(points, T, axis=0)
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(points[:1], T, axis=0)
    target = np.linspace(0.0, s[-1], T)
    out = np.stack([np.interp(target, s, points[:, k]) for k in range(points.shape[1])], axis=1)
    out[0] = points[0]
    out[-1] = points[-1]
    return out


def astar(
    grid: OccupancyGrid,
    start,
    goal,
    snap_radius: float = 0.3,
    shortcut: bool = True,
) -> BasePath | None:
    """Shortest 8-connected grid path from ``start`` to ``goal`` (world x, y), or ``None``
    when there is none (including a start/goal with no free cell within ``snap_radius``).

    With ``shortcut=True`` the cell path is reduced by :func:`shortcut_path`; resample it
    with :func:`resample_path` for a trajectory of ``T`` waypoints.
    """
    start = np.asarray(start, float).reshape(2)
    goal = np.asarray(goal, float).reshape(2)
    cs, s_snap = grid.snap(start, snap_radius)
    cg, g_snap = grid.snap(goal, snap_radius)
    if cs is None or cg is None:
        return None
    lab = grid._labels
    if lab is not None and lab[cs] != lab[cg]:
        return None  # known disconnected: skip the search
    cells, expanded = _astar_cells(grid.blocked, cs, cg)
    if cells is None:
        return None
    centres = grid.centre_of(cells)
    # exact endpoints replace the first/last cell centres
    pts = np.concatenate([start[None], centres[1:-1], goal[None]]) if len(cells) >= 2 else np.stack([start, goal])
    if shortcut:
        pts = _shortcut_with_endpoints(grid, pts, s_snap, g_snap, centres)
    return BasePath(points=pts, cells=cells, length=path_length(pts), start_snapped=s_snap,
                    goal_snapped=g_snap, expanded=expanded)


def _shortcut_with_endpoints(grid, pts, s_snap, g_snap, centres):
    """Shortcut the interior; an endpoint in a blocked cell (snapped) keeps its straight
    link to its snapped cell centre instead of being joined through obstacles."""
    head = [pts[0]] if s_snap else []
    tail = [pts[-1]] if g_snap else []
    core = pts.copy()
    if s_snap:
        core[0] = centres[0]
    if g_snap:
        core[-1] = centres[-1]
    core = shortcut_path(grid, core)
    parts = ([np.array(head)] if head else []) + [core] + ([np.array(tail)] if tail else [])
    out = np.concatenate(parts)
    # drop consecutive duplicates
    keep = np.ones(len(out), bool)
    keep[1:] = np.any(np.abs(np.diff(out, axis=0)) > 1e-12, axis=1)
    return out[keep]


# --------------------------------------------------------------------------------------
# The base's box footprint at any yaw, and a yaw schedule along a path
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BaseFootprint:
    """The base's box footprint among the 2-D obstacle footprints: exact for every yaw.

    The occupancy grid inflates by the base's half *width* so that A* finds the paths the
    base can take when it turns the right way; whether it does is this model's question.
    """

    obstacles: tuple[Box2D | Disc2D, ...]
    half_extents: tuple[float, float]

    def blocked(self, xy, yaw: float, clearance: float = 0.0) -> np.ndarray:
        """``(k,)`` bool: the box at each of ``xy`` (k, 2) with heading ``yaw`` comes closer
        than ``clearance`` to (or overlaps) an obstacle."""
        box = Box2D((0.0, 0.0), tuple(self.half_extents), float(yaw))
        return blocked_predicate(self.obstacles, footprint=box, inflation=clearance)(np.asarray(xy, float))

    def free(self, x: float, y: float, yaw: float, clearance: float = 0.0) -> bool:
        """The box at ``(x, y)`` with heading ``yaw`` keeps ``clearance`` from every obstacle."""
        if clearance > 0:
            return not bool(self.blocked(np.array([[x, y]]), yaw, clearance)[0])
        return bool(self.free_poses(np.array([[x, y]], float), np.array([yaw], float))[0])

    def free_poses(self, xy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """``(k,)`` bool: the box at each of ``xy`` (k, 2) with its own heading ``yaw`` (k,)
        overlaps no obstacle.

        Hot (IK seeds are drawn in blocks and the first free one kept): one separating-axis
        test of every pose against every box obstacle at once (:meth:`_arrays`, built once),
        and the point-box distance of every disc; the same tests as :meth:`blocked`."""
        corners, axes, extent, radii, discs = self._arrays
        xy, yaw = np.asarray(xy, float).reshape(-1, 2), np.asarray(yaw, float).reshape(-1)
        half = np.asarray(self.half_extents, float)
        c, s = np.cos(yaw), np.sin(yaw)
        own_axes = np.stack([np.stack([c, s], 1), np.stack([-s, c], 1)], 1)  # (k, 2, 2): rows are the box's x, y
        free = np.ones(len(xy), bool)
        if len(discs):  # disc centres in each box's frame: the point-box distance of blocked_predicate
            local = np.abs(np.einsum("kdi,kai->kda", discs[None] - xy[:, None], own_axes)) - half
            d = np.linalg.norm(np.maximum(local, 0.0), axis=2) + np.minimum(local.max(axis=2), 0.0)
            free &= ~np.any(d < radii, axis=1)
        if not len(corners):
            return free
        # separating axes: the footprint's two (its own extent there is centre ± half) and
        # each obstacle's two (the obstacle's extent there is constant, see _arrays)
        own = xy[:, None, :] + np.einsum("ca,kai->kci", _SIGNS * half, own_axes)  # (k, 4, 2) corners
        pb = np.einsum("nci,kai->knac", corners, own_axes)  # obstacle corners on the footprint's axes
        mid = np.einsum("kai,ki->ka", own_axes, xy)[:, None, :]
        sep = (pb.max(axis=3) < mid - half) | (pb.min(axis=3) > mid + half)  # (k, n, 2)
        pa = np.einsum("kci,nai->knac", own, axes)  # footprint corners on the obstacles' axes
        sep |= (pa.max(axis=3) < extent[None, :, :, 0]) | (pa.min(axis=3) > extent[None, :, :, 1])
        return free & np.all(np.any(sep, axis=2), axis=1)

    @cached_property
    def _arrays(self):
        """Box obstacles' corners (k, 4, 2), their two axes (k, 2, 2) and their extent along
        them (k, 2, 2: min, max); disc radii and centres."""
        boxes = [o for o in self.obstacles if isinstance(o, Box2D)]
        discs = [o for o in self.obstacles if isinstance(o, Disc2D)]
        corners = np.array([_box_corners(np.asarray(b.center, float)[None], np.asarray(b.half_extents, float),
                                         b.yaw)[0] for b in boxes]).reshape(-1, 4, 2)
        axes = np.array([[[math.cos(a), math.sin(a)] for a in (b.yaw, b.yaw + math.pi / 2)] for b in boxes])
        axes = axes.reshape(-1, 2, 2)
        proj = np.einsum("kci,kai->kac", corners, axes)  # (k, 2 axes, 4 corners)
        extent = np.stack([proj.min(axis=2), proj.max(axis=2)], axis=2)  # (k, 2, [min, max])
        return (corners, axes, extent, np.array([o.radius for o in discs], float),
                np.array([o.center for o in discs], float).reshape(-1, 2))


def yaw_schedule(footprint: BaseFootprint, points: np.ndarray, yaw_start: float, yaw_goal: float,
                 limits: tuple[float, float], max_step: float, clearance: float = 0.0,
                 bins: int = 72, pull: float = 0.1) -> np.ndarray | None:
    """A heading per point of a base path that keeps the box footprint free.

    Dynamic programming over ``bins`` headings within the yaw joint's ``limits`` (a yaw
    joint with limits cannot wrap, so turning from 3 to −3 rad is 6 rad of motion): the
    least total turning, plus ``pull`` times the distance from the straight start-to-goal
    schedule, with at most ``max_step`` rad between consecutive points and the first and
    last headings fixed. Points where the start or goal heading itself is blocked keep
    their heading (the caller's start and goal are collision-free configurations). None
    when no schedule keeps every interior point free.
    """
    pts = np.asarray(points, float)
    T = len(pts)
    lo, hi = float(limits[0]), float(limits[1])
    if T < 3 or not np.isfinite(lo) or not np.isfinite(hi):
        return None
    cand = np.linspace(lo, hi, bins)
    linear = np.linspace(yaw_start, yaw_goal, T)
    yaws = [np.array([yaw_start])] + [cand] * (T - 2) + [np.array([yaw_goal])]
    inner = ~np.stack([footprint.blocked(pts[1:-1], y, clearance) for y in cand], axis=1)  # (T - 2, bins)
    free = [np.ones(1, bool), *inner, np.ones(1, bool)]
    cost = np.zeros(1)
    back: list[np.ndarray] = []
    for t in range(1, T):
        step = np.abs(yaws[t][:, None] - yaws[t - 1][None, :])  # (new, previous)
        total = cost[None, :] + step
        total[step > max_step + 1e-9] = np.inf
        best = np.argmin(total, axis=1)
        cost = total[np.arange(len(yaws[t])), best] + pull * np.abs(yaws[t] - linear[t])
        cost[~free[t]] = np.inf
        back.append(best)
    if not np.isfinite(cost[0]):
        return None
    out = np.empty(T)
    k = 0
    for t in range(T - 1, 0, -1):
        out[t] = yaws[t][k]
        k = back[t - 1][k]
    out[0] = yaw_start
    return out
