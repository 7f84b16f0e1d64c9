"""Reach regions derived from IK reachability, for actions whose scene gives none.

The paper's baselines sample their base goals from regions "empirically determined (i.e.,
for mobile base poses in this region, the existence of an arm pose to grasp the handle is
guaranteed)" (Sec. "Comparisons with Baselines"); a problem folder may give them as
``objects.<name>.regions``. Where it does not, :func:`derive_region` finds one for the
action in the current world, deterministically for the request's seeded generator:

1. sample whole-body IK goal configurations of the action with the core's goal sampler
   (:func:`smmp.refine.candidate_goals`: the orchestrator's IK seeds around the target,
   collision-free with the goal margin, the base reachable on the occupancy grid);
2. take their bases (x, y, yaw) and, for each, its neighbours: the bases within
   ``radius_xy`` metres and ``radius_yaw`` radians of it. The anchor is the base with the
   most neighbours (the densest cluster, where IK succeeds most often); ties go to the base
   of least weighted travel from the current configuration;
3. the region is the box spanned by the anchor's neighbours, padded by ``padding_xy``
   metres on each side and ``padding_yaw`` radians at each end of the yaw interval (taken
   around the anchor's yaw, so a cluster across ±π stays one interval). A floating base's
   other joints (height, roll, pitch) get the neighbours' span too, padded alike.

Why a cluster and not the span of every IK base: the core's seeds surround the target at
every heading, so the span of all bases is a box around the target itself with the whole
yaw range, and almost none of its poses reaches (the region refiner then spends its budget
on misses). A cluster is what the paper's regions are: a patch of base poses in front of
the target, facing it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from smmp import angles
from smmp.ik import weighted_distance
from smmp.problem import Region
from smmp.refine import GoalRequest, candidate_goals
from smmp.world import FLOOR_POSE_JOINTS

RADIUS_XY = 0.3  # m: bases this close ...
RADIUS_YAW = 0.5  # rad: ... and this alike in heading are neighbours (one cluster)
PADDING_XY = 0.05  # m added on each side of the cluster's span
PADDING_YAW = 0.1  # rad added at each end of the cluster's yaw interval


@dataclass(frozen=True, eq=False)
class DerivedRegion:
    """A derived region, the IK bases it came from and what the derivation saw."""

    region: Region | None  # None: no IK goal was found
    bases: np.ndarray  # (n, 3): x, y, yaw of every IK goal found
    members: tuple[int, ...]  # indices into ``bases`` of the anchor's cluster
    sampling: str  # the goal sampler's report
    # a floating base's other joints (height, roll, pitch): name -> the cluster's padded span
    other_joints: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    arms: np.ndarray | None = None  # (len(members), arm DoFs): the cluster's arm poses (IK witnesses)

    def info(self) -> dict:
        r = self.region
        out = {"source": "derived from IK reachability", "ik_goals": len(self.bases),
               "cluster": len(self.members), "sampling": self.sampling}
        if r is not None:
            out.update(x=[round(v, 4) for v in r.x], y=[round(v, 4) for v in r.y], yaw=[round(v, 4) for v in r.yaw])
        if self.other_joints:
            out["base_joints"] = {n: [round(v, 4) for v in span] for n, span in self.other_joints.items()}
        return out


def floor_dofs(akr) -> list[int]:
    """Indices of the base's floor pose in q: ``base_x``, ``base_y`` and, when the base has
    one, ``base_yaw`` (a floating base's height, roll and pitch are not part of a region)."""
    names = list(akr.compiled.joint_names)
    return [names.index(n) for n in FLOOR_POSE_JOINTS if n in names]


def neighbours(bases: np.ndarray, i: int, radius_xy: float = RADIUS_XY, radius_yaw: float = RADIUS_YAW) -> np.ndarray:
    """Indices of the bases within ``radius_xy`` and ``radius_yaw`` of base ``i`` (itself included)."""
    b = np.asarray(bases, float)
    dxy = np.linalg.norm(b[:, :2] - b[i, :2], axis=1)
    dyaw = np.abs(angles.turn(b[:, 2] - b[i, 2]))
    return np.flatnonzero((dxy <= radius_xy) & (dyaw <= radius_yaw))


def region_of_cluster(bases: np.ndarray, cost: np.ndarray | None = None, *, radius_xy: float = RADIUS_XY,
                      radius_yaw: float = RADIUS_YAW, padding_xy: float = PADDING_XY,
                      padding_yaw: float = PADDING_YAW) -> tuple[Region, tuple[int, ...]]:
    """The padded box of the densest cluster of ``bases`` ((n, 3) x, y, yaw) and its
    members; ties of cluster size go to the least ``cost`` (default: the first base)."""
    b = np.asarray(bases, float)
    if len(b) == 0:
        raise ValueError("region_of_cluster: no bases")
    cost = np.zeros(len(b)) if cost is None else np.asarray(cost, float)
    groups = [neighbours(b, i, radius_xy, radius_yaw) for i in range(len(b))]
    anchor = min(range(len(b)), key=lambda i: (-len(groups[i]), cost[i], i))
    members = groups[anchor]
    pts = b[members]
    dyaw = angles.turn(pts[:, 2] - b[anchor, 2])
    yaw0 = float(b[anchor, 2])
    lo_yaw = yaw0 + float(dyaw.min()) - padding_yaw
    hi_yaw = yaw0 + float(dyaw.max()) + padding_yaw
    region = Region(x=(float(pts[:, 0].min()) - padding_xy, float(pts[:, 0].max()) + padding_xy),
                    y=(float(pts[:, 1].min()) - padding_xy, float(pts[:, 1].max()) + padding_xy),
                    yaw=(lo_yaw, hi_yaw))
    return region, tuple(int(k) for k in members)


def derive_region(request: GoalRequest, *, goals: int, max_tries: int, collision_margin: float,
                  radius_xy: float = RADIUS_XY, radius_yaw: float = RADIUS_YAW, padding_xy: float = PADDING_XY,
                  padding_yaw: float = PADDING_YAW) -> DerivedRegion:
    """The reach region of ``request``'s action from ``goals`` IK goal configurations (at
    most ``max_tries`` IK solves), drawn with ``request.rng`` (see the module docstring)."""
    problem = request.problem
    akr = problem.akr
    found, report = candidate_goals(request, goals, max_tries, collision_margin)
    fd = floor_dofs(akr)
    if not found:
        return DerivedRegion(None, np.zeros((0, 3)), (), report.describe())
    bases = np.array([q[fd] for q in found], float)
    if bases.shape[1] < 3:  # a base without a heading: any yaw
        bases = np.hstack([bases, np.zeros((len(bases), 3 - bases.shape[1]))])
    cost = np.array([weighted_distance(problem.q_start, q, request.weights) for q in found])
    region, members = region_of_cluster(bases, cost, radius_xy=radius_xy, radius_yaw=radius_yaw,
                                        padding_xy=padding_xy, padding_yaw=padding_yaw)
    if len(fd) < 3:
        region = Region(region.x, region.y)
    cluster = np.array([found[k] for k in members])
    return DerivedRegion(region, bases, members, report.describe(), other_spans(akr, cluster, padding_xy, padding_yaw),
                         cluster[:, akr.arm_dofs])


def other_spans(akr, configs: np.ndarray, padding_m: float, padding_rad: float) -> dict[str, tuple[float, float]]:
    """The span of each base joint outside the floor pose (a floating base's height, roll,
    pitch) over ``configs``, padded (metres for prismatic joints, radians for the others)
    and kept within the joint's limits."""
    c = akr.compiled
    fd = set(floor_dofs(akr))
    out = {}
    for i in akr.base_dofs:
        if i in fd:
            continue
        name = c.joint_names[i]
        pad = padding_m if akr.tree.joints[name].type == "prismatic" else padding_rad
        lo = max(float(c.lower[i]), float(configs[:, i].min()) - pad)
        hi = min(float(c.upper[i]), float(configs[:, i].max()) + pad)
        out[name] = (lo, hi)
    return out

