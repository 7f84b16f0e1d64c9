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
"""

from __future__ import annotations

import numpy as np

from smmp.errors import SmmpError
from smmp.ik import IKSettings, solve_ik, weighted_distance
from smmp.motion import JointGoal
from smmp.refine import GoalRequest, GoalSelection

TIE_WEIGHT = 1e-3  # weighted travel breaks ties of base displacement (m)


class RegionGoal:
    def __init__(self, max_solutions: int = 50, max_tries: int = 20000, collision_margin: float = 0.02,
                 arm_spread: float = 0.5, inside_region: bool = True, move_base: bool = False):
        self.max_solutions = max_solutions
        self.max_tries = max_tries
        self.collision_margin = collision_margin
        self.arm_spread = arm_spread
        self.inside_region = inside_region
        self.move_base = move_base

    def seed(self, request: GoalRequest, rng: np.random.Generator) -> np.ndarray:
        """A base pose uniform in the region, the arm near its current values, the object at its goal."""
        problem = request.problem
        akr = problem.akr
        region = problem.scene.base_region
        lo, hi = akr.compiled.lower, akr.compiled.upper
        q = np.array(problem.q_start, dtype=float)
        base = region.sample(rng)
        q[akr.base_dofs[:3]] = base[: len(akr.base_dofs[:3])]
        arm = np.asarray(akr.arm_dofs)
        q[arm] = np.clip(q[arm] + rng.normal(0.0, self.arm_spread, len(arm)), lo[arm], hi[arm])
        goal = problem.goal
        if isinstance(goal, JointGoal):
            names = akr.compiled.joint_names
            for j, v in zip(goal.joints, goal.values):
                q[names.index(j)] = v
        return q

    def select_goals(self, request: GoalRequest) -> GoalSelection:
        problem = request.problem
        akr = problem.akr
        region = problem.scene.base_region
        if region is None:
            raise SmmpError(f"{problem.action}: the region refiner needs a base-pose region of the object "
                            "(scene.toml: objects.<name>.regions.reach for pick-akr, .final for place-akr)")
        active = np.zeros(akr.nq, bool)
        active[akr.arm_dofs] = True
        if self.move_base:
            active[akr.base_dofs] = True
        if not isinstance(problem.goal, JointGoal):
            active[akr.object_dofs] = True  # a pose goal for a held object: its joints are free
        grid = problem.scene.grid
        start_xy = problem.q_start[akr.base_dofs[:2]]
        rng = request.rng
        ranked, found, tries = [], 0, 0
        while found < self.max_solutions and tries < self.max_tries and not request.deadline.expired():
            tries += 1
            q0 = self.seed(request, rng)
            q, ok = solve_ik(akr, problem.goal, q0, IKSettings(), active=active,
                             collision_margin=self.collision_margin, resting=problem.resting_pairs)
            if not ok:
                continue
            x, y = q[akr.base_dofs[0]], q[akr.base_dofs[1]]
            yaw = q[akr.base_dofs[2]] if len(akr.base_dofs) > 2 else None
            if self.inside_region and not region.contains(x, y, yaw):
                continue
            if grid is not None and not grid.reachable(start_xy, np.array([x, y])):
                continue
            found += 1
            cost = float(np.linalg.norm(q[akr.base_dofs] - q0[akr.base_dofs])) + \
                TIE_WEIGHT * weighted_distance(problem.q_start, q, request.weights)
            ranked.append((cost, tries, q))
        return GoalSelection(tuple(q for _, _, q in sorted(ranked, key=lambda t: t[:2])),
                             {"solutions": found, "tries": tries})
