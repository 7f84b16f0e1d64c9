"""The ``region`` refiner: the baselines' base goal, sampled from an empirical region.

Non-SMMP baselines need the base pose for reaching the handle and the base pose after
opening (paper, "Comparisons with Baselines"); they are sampled from the regions of the
problem folder (``objects.<name>.regions.reach`` / ``.final``, handed over as
``MotionProblem.scene.base_region``). As the authors did (docs/reference-setup.md): whole-body IK from
random seeds whose base is uniform in the region (arm near its current configuration,
object joints at their goal values), up to ``max_tries`` tries or ``max_solutions``
collision-free solutions, ranked by how far the base moved from its seed, ties (and the
default ``move_base = False``, where the base stays exactly at the sampled pose, as the
paper describes the regions: "for mobile base poses in this region, the existence of an
arm pose to grasp the handle is guaranteed") broken by the least weighted travel from the
current configuration. Solutions whose base left the region are discarded
(``inside_region``), so the base goal is always a pose of the region.

Whole-body IK (``move_base = True``, the reference's variant) rarely stays inside the
shipped regions (0.2 x 0.35 m): on door_corridor 0 of 200 seeds did, against 74 of 200
with the base held at the sample.

Where the scene gives no region for the action (rigid objects and tools usually have
none), the region is derived from IK reachability in the current world
(:mod:`smmp_baselines.reach`, ``derive = True``); the goal selection's info says which
(``region.source``) and gives the region. A reach moves the base with the arm as it is
before the arm moves: for a pick, a base pose at which the robot with its arm as it is
collides is no base goal (``arrival_clear``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from smmp.errors import SmmpError
from smmp.ik import IKSettings, solve_ik, weighted_distance
from smmp.motion import JointGoal, MotionProblem
from smmp.problem import Region
from smmp.refine import GoalRequest, GoalSelection
from smmp.validate import colliding_pair_ids

from smmp_baselines.reach import derive_region, floor_dofs

TIE_WEIGHT = 1e-3  # weighted travel breaks ties of base displacement (m)


@dataclass(frozen=True, eq=False)
class RegionSampling:
    """Where a refiner samples base goals: the region (None: none could be had, see
    ``why_none``), what to report about it, and for a derived region the spans of a
    floating base's other joints and the arm poses of the IK goals it came from."""

    region: Region | None
    info: Mapping[str, Any]
    why_none: str = ""
    other_joints: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    arms: np.ndarray | None = None


class RegionGoal:
    def __init__(self, max_solutions: int = 50, max_tries: int = 20000, collision_margin: float = 0.02,
                 arm_spread: float = 0.5, inside_region: bool = True, move_base: bool = False,
                 derive: bool = True, derive_goals: int = 30, derive_tries: int = 600, arrival_clear: bool = True):
        self.max_solutions = max_solutions
        self.max_tries = max_tries
        self.collision_margin = collision_margin
        self.arm_spread = arm_spread
        self.inside_region = inside_region
        self.move_base = move_base
        self.derive = derive
        self.derive_goals = derive_goals
        self.derive_tries = derive_tries
        self.arrival_clear = arrival_clear

    def seed(self, request: GoalRequest, rng: np.random.Generator, sampling: "RegionSampling | None" = None) -> np.ndarray:
        """A base pose uniform in the region (default: the scene's) and in the spans of a
        floating base's other joints (derived regions; else they stay as they are), the arm
        near its current values (derived regions: near one of the cluster's arm poses,
        drawn uniformly), the object at its goal."""
        problem = request.problem
        akr = problem.akr
        sampling = sampling or RegionSampling(problem.scene.base_region, {})
        lo, hi = akr.compiled.lower, akr.compiled.upper
        q = np.array(problem.q_start, dtype=float)
        fd = floor_dofs(akr)
        q[fd] = sampling.region.sample(rng)[: len(fd)]
        for name, span in sampling.other_joints.items():
            q[akr.compiled.joint_names.index(name)] = rng.uniform(*span)
        arm = np.asarray(akr.arm_dofs)
        centre = q[arm] if sampling.arms is None else sampling.arms[rng.integers(len(sampling.arms))]
        q[arm] = np.clip(centre + rng.normal(0.0, self.arm_spread, len(arm)), lo[arm], hi[arm])
        goal = problem.goal
        if isinstance(goal, JointGoal):
            names = akr.compiled.joint_names
            for j, v in zip(goal.joints, goal.values):
                q[names.index(j)] = v
        return q

    def region_for(self, request: GoalRequest) -> "RegionSampling":
        """Where the action's base goals are sampled: the scene's region, else one derived
        from IK reachability (or none, and why)."""
        problem = request.problem
        region = problem.scene.base_region
        if region is not None:
            return RegionSampling(region, {"source": "scene", "x": list(region.x), "y": list(region.y),
                                           "yaw": list(region.yaw)})
        if not self.derive:
            raise SmmpError(f"{problem.action}: the region refiner needs a base-pose region of the object "
                            "(scene.toml: objects.<name>.regions.reach for pick-akr, .final for place-akr), "
                            "or derive = true")
        derived = derive_region(request, goals=self.derive_goals, max_tries=self.derive_tries,
                                collision_margin=self.collision_margin)
        why = "" if derived.region is not None else f"no reach region could be derived ({derived.sampling})"
        return RegionSampling(derived.region, derived.info(), why, dict(derived.other_joints), derived.arms)

    def select_goals(self, request: GoalRequest) -> GoalSelection:
        problem = request.problem
        akr = problem.akr
        sampling = self.region_for(request)
        region, region_info = sampling.region, sampling.info
        if region is None:
            return GoalSelection((), {"region": region_info}, why_none=sampling.why_none)
        active = np.zeros(akr.nq, bool)
        active[akr.arm_dofs] = True
        if self.move_base:
            active[akr.base_dofs] = True
        if not isinstance(problem.goal, JointGoal):
            active[akr.object_dofs] = True  # a pose goal for a held object: its joints are free
        grid = problem.scene.grid
        start_xy = problem.q_start[akr.base_dofs[:2]]
        check_arrival = self.arrival_clear and problem.akr.obj is None  # a reach: the arm moves after the base
        fd = floor_dofs(akr)
        rng = request.rng
        footprint = problem.scene.footprint
        ranked, found, tries, blocked, base_blocked = [], 0, 0, 0, 0
        while found < self.max_solutions and tries < self.max_tries and not request.deadline.expired():
            tries += 1
            q0 = self.seed(request, rng, sampling)
            heading = q0[fd[2]] if len(fd) > 2 else 0.0
            if footprint is not None and not self.move_base and not footprint.free(q0[fd[0]], q0[fd[1]], heading):
                base_blocked += 1  # the base body itself in an obstacle: no arm IK can help
                continue
            if check_arrival and not self.move_base and not arrival_clear(problem, q0):
                blocked += 1
                continue
            q, ok = solve_ik(akr, problem.goal, q0, IKSettings(), active=active,
                             collision_margin=self.collision_margin, resting=problem.resting_pairs)
            if not ok:
                continue
            x, y = q[fd[0]], q[fd[1]]
            yaw = q[fd[2]] if len(fd) > 2 else None
            if self.inside_region and not region.contains(x, y, yaw):
                continue
            if grid is not None and not grid.reachable(start_xy, np.array([x, y])):
                continue
            if check_arrival and self.move_base and not arrival_clear(problem, q):
                blocked += 1
                continue
            found += 1
            cost = float(np.linalg.norm(q[akr.base_dofs] - q0[akr.base_dofs])) + \
                TIE_WEIGHT * weighted_distance(problem.q_start, q, request.weights)
            ranked.append((cost, tries, q))
        info = {"solutions": found, "tries": tries, "base_blocked": base_blocked, "region": region_info}
        if check_arrival:
            info["arrival_blocked"] = blocked
        why_none = "" if ranked else (f"{tries} tries in the region, none held the goal"
                                      + (f" ({blocked} base poses blocked with the arm as it is)" if blocked else ""))
        return GoalSelection(tuple(q for _, _, q in sorted(ranked, key=lambda t: t[:2])), info, why_none=why_none)


def arrival_clear(problem: MotionProblem, q: np.ndarray) -> bool:
    """The robot at ``q``'s base pose, its arm (and a tool it holds) as at the start:
    collision-free as the validator judges it."""
    akr = problem.akr
    arrive = np.array(problem.q_start, dtype=float)
    arrive[akr.base_dofs] = q[akr.base_dofs]
    return colliding_pair_ids(akr.compiled, arrive, problem.resting_pairs) is None
