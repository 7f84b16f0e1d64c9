"""The ``rrt-connect`` motion backend: OMPL's RRT-Connect in the A-Space (SMMP+RC).

The paper's SMMP+RC baseline solves the motion problems SMMP formulates with OMPL's
RRT-Connect; this backend does that on the AKR joint space:

* **space**: ``RealVectorStateSpace`` over the AKR joints with the AKR joint limits; the
  base x/y bounds are a box around the start and goal base positions padded by
  ``base_padding`` (``base_bounds = "box"``, the default) or the arena covered by the
  problem's base occupancy grid (``"arena"``), always clipped to the joint limits and
  widened to contain start and goal. The box keeps the sampling volume (and, on the
  constraint manifold, the projection distances) small.
* **constraint**: with a chain constraint (``chain_dim > 0``: a door or drawer held at its
  handle) the planner runs on the manifold ``h_chain(q) = 0`` with OMPL's constrained
  planning: an ``ob.Constraint`` whose function and analytic Jacobian are
  ``akr.chain_residual``/``akr.chain_jacobian``, wrapped in an ``AtlasStateSpace``
  (default) or a ``ProjectedStateSpace`` (``constrained_space``).
* **validity**: a state is valid when it is within the joint limits and no collision pair
  (obstacles and self) is closer than ``clearance``. The margin makes up for OMPL's
  discrete motion checking (segments are checked every ``resolution`` in joint space;
  constrained motions every ``delta`` along the manifold). If the start or goal is closer
  than ``clearance`` to something (a gripper at a handle is), the margin drops to 90 % of
  their clearance.
* **goals**: the query's goal and its ``alternatives`` (the refiner's next-ranked goals), at
  most ``max_goals``, each wrapped, projected onto the manifold and checked, become OMPL goal
  states: RRT-Connect grows a goal tree from each as it samples them, so the budget is spent
  across all of them instead of on the first (a goal the base can hardly reach no longer
  takes the whole budget). The path ends at whichever it reached (``info.goal_reached``).
* **budget**: ``min(query.time_budget, time_limit)`` (``time_limit <= 0``: the query's)
  covers planning, simplification and post-processing; the planner gets what is left after
  reserving the simplification time. ``APPROXIMATE_SOLUTION`` (what RRT-Connect reports on
  an unsolvable problem) counts as failure.
* **path**: ``simplifySolution`` (on the constrained space for constrained problems, so
  shortcuts stay on the manifold), ``interpolate`` to at least ``waypoints`` states, then,
  on a manifold, every waypoint projected with Gauss-Newton steps and midpoints inserted
  until each straight chord between waypoints stays within ``chord_tolerance`` of the
  manifold (the validator interpolates linearly and allows 2e-2 between waypoints), so a
  constrained trajectory usually has more than ``waypoints`` waypoints.
* **check**: the result is validated with the core validator before it is returned; a
  rejected path (a corner clipped between discrete checks) triggers another planning
  attempt with a 1.5x margin while time and ``attempts`` remain.

Determinism: OMPL's random generators are seeded from ``query.seed`` through
``ompl.util.RNG.setSeed`` before every solve. RRT-Connect's sample sequence is then fixed,
so when a path is found well within the budget and simplification converges within its
time, the trajectory is identical run to run. Runs cut short by a timer (the planner's
budget or the simplification time) stop at a wall-clock-dependent point and are not
exactly repeatable.

OMPL objects are created per solve (never at module level: nanobind reports leaks at
exit otherwise) and OMPL's log output is switched off while the backend runs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from smmp.goals import goal_reached
from smmp.kinematics.collision import pair_distances
from smmp.motion import Deadline, Failure, MotionProblem, MotionQuery, MotionResult, Trajectory, failed
from smmp.validate import validate
from smmp_ompl.manifold import chain_error, densify, project

SPACES = ("atlas", "projected")
BASE_BOUNDS = ("box", "arena")
MARGIN_GROWTH = 1.5  # margin factor of a new attempt after the validator rejected a path
START_GOAL_MARGIN = 0.9  # margin at most this fraction of the start/goal clearance
MIN_PLAN_TIME = 0.05  # s: do not start a planning attempt with less than this


@dataclass
class RRTConnectSettings:
    """Everything the backend can be told (the component parameters, see plugin.py)."""

    waypoints: int = 30
    time_limit: float = 0.0  # s; <= 0: the problem's time budget (paper: 300 s per action)
    clearance: float = 0.02  # m: states keep this distance from obstacles and own links
    resolution: float = 0.01  # joint-space length (rad, m) between OMPL's motion checks
    delta: float = 0.05  # step along the manifold of constrained motions (OMPL's default)
    base_bounds: str = "box"
    base_padding: float = 1.5  # m around start and goal ("box")
    constrained_space: str = "atlas"
    constraint_tolerance: float = 1e-4  # OMPL's projection tolerance on h_chain (max-abs)
    range: float = 0.0  # RRT-Connect step; <= 0: OMPL's default (atlas: its rho_s)
    atlas_rho: float = 0.0  # chart radius; <= 0: OMPL's default (0.1)
    atlas_epsilon: float = 0.0  # chart validity distance; <= 0: OMPL's default (0.05)
    atlas_exploration: float = 0.0  # in (0, 1): share of samples that grow the atlas; <= 0: default (0.75)
    simplify_time: float = 1.0  # s, at most, for simplifySolution
    chord_tolerance: float = 5e-3  # chain error allowed on chords between waypoints
    attempts: int = 3  # planning attempts when the validator rejects a path
    wrap_goal: bool = True  # revolute goal values +-2 pi (same pose) nearer the start, within limits
    max_goals: int = 8  # goal configurations planned towards at once: the query's goal and its alternatives


class _ChainConstraint:
    """Factory of an ``ob.Constraint`` subclass instance for ``akr`` (OMPL imported lazily)."""

    @staticmethod
    def create(akr, tolerance: float):
        from ompl import base as ob

        class ChainConstraint(ob.Constraint):
            def __init__(self):
                super().__init__(akr.nq, akr.chain_dim)
                self.calls = 0

            def function(self, x, out):
                self.calls += 1
                out[:] = akr.chain_residual(np.asarray(x, dtype=float))

            def jacobian(self, x, out):
                out[:, :] = akr.chain_jacobian(np.asarray(x, dtype=float))

        c = ChainConstraint()
        c.setTolerance(float(tolerance))
        return c


def wrap_towards(akr, q_goal, q_start) -> np.ndarray:
    """``q_goal`` with each revolute joint shifted by a multiple of 2 pi (the same robot and
    object pose, so the same task goal, collisions and chain residual) to the value nearest
    ``q_start`` that is within the joint limits.

    The refiner may return a base yaw of -3.1 for a start at +1.7; within [-pi, pi] and
    without wrap-around the planner would have to turn the base the long way round.
    """
    c = akr.compiled
    q = np.asarray(q_goal, dtype=float).copy()
    for i, name in enumerate(c.joint_names):
        if akr.tree.joints[name].type != "revolute":
            continue
        k = np.round((q_start[i] - q[i]) / (2 * np.pi))
        for cand in (q[i] + 2 * np.pi * k, q[i] + 2 * np.pi * (k - 1), q[i] + 2 * np.pi * (k + 1)):
            if c.lower[i] - 1e-9 <= cand <= c.upper[i] + 1e-9 and abs(cand - q_start[i]) < abs(q[i] - q_start[i]):
                q[i] = float(np.clip(cand, c.lower[i], c.upper[i]))
    return q


def min_clearance(compiled, q) -> float:
    """Smallest signed distance over the collision pairs at ``q`` (inf without pairs)."""
    res = pair_distances(compiled, q)
    return float(np.min(res.distance)) if len(res.distance) else float("inf")


class RRTConnectBackend:
    """OMPL RRT-Connect on the AKR joint space, on the chain manifold when there is one."""

    def __init__(self, **params):
        self.settings = RRTConnectSettings(**params)
        s = self.settings
        if s.constrained_space not in SPACES or s.base_bounds not in BASE_BOUNDS:
            raise ValueError("rrt-connect: bad constrained_space or base_bounds")

    # -- problem set-up ------------------------------------------------------------------
    def bounds(self, problem: MotionProblem, goals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sampling bounds containing the start and every goal (``goals``: one per row)."""
        akr, s = problem.akr, self.settings
        lo, hi = akr.compiled.lower.copy(), akr.compiled.upper.copy()
        ends = np.vstack([problem.q_start, np.atleast_2d(goals)])
        xy = np.asarray(akr.base_dofs[:2], dtype=int)
        if len(xy) == 2:
            if s.base_bounds == "box":
                blo, bhi = ends[:, xy].min(0) - s.base_padding, ends[:, xy].max(0) + s.base_padding
            else:
                blo, bhi = lo[xy], hi[xy]
            grid = problem.scene.grid
            if grid is not None:  # the arena
                blo = np.maximum(blo, grid.lower)
                bhi = np.minimum(bhi, grid.lower + np.asarray(grid.shape) * grid.resolution)
            lo[xy], hi[xy] = np.maximum(lo[xy], blo), np.minimum(hi[xy], bhi)
        lo, hi = np.minimum(lo, ends.min(0)), np.maximum(hi, ends.max(0))
        span = np.where(np.isfinite(hi - lo), hi - lo, 0.0)
        lo = np.where(np.isfinite(lo), lo, ends.min(0) - 2 * np.pi)  # unbounded joints: +-2 pi
        hi = np.where(np.isfinite(hi), hi, ends.max(0) + 2 * np.pi)
        hi = np.where(span <= 0, lo + 1e-9, hi)  # OMPL wants low < high
        return lo, hi

    # -- the backend ---------------------------------------------------------------------
    def solve(self, problem: MotionProblem, query: MotionQuery, initialiser=None) -> MotionResult:
        """Plan ``problem``; ``initialiser`` is not used (RRT-Connect needs no initial guess)."""
        from ompl import util as ou

        level = ou.getLogLevel()
        ou.setLogLevel(ou.LOG_NONE)
        try:
            return self._solve(problem, query)
        finally:
            ou.setLogLevel(level)

    def _solve(self, problem: MotionProblem, query: MotionQuery) -> MotionResult:
        s = self.settings
        t0 = time.perf_counter()
        budget = query.time_budget if s.time_limit <= 0 else min(query.time_budget, s.time_limit)
        deadline = Deadline(budget)
        akr = problem.akr
        compiled = akr.compiled
        info: dict = {"space": "real-vector" if akr.chain_dim == 0 else s.constrained_space, "budget_s": budget}

        def fail(failure: Failure, reason: str, attempts: int = 0) -> MotionResult:
            info["time_s"] = time.perf_counter() - t0
            return failed(failure, reason, iterations=attempts, planning_time_s=time.perf_counter() - t0, info=info)

        q_start = np.asarray(problem.q_start, dtype=float).copy()
        if akr.chain_dim > 0 and chain_error(akr, q_start) > s.constraint_tolerance:
            return fail(Failure.CHAIN, f"start violates the chain constraint (error {chain_error(akr, q_start):.3g})")
        clear_start = min_clearance(compiled, q_start)
        if clear_start < 0:
            return fail(Failure.COLLISION, "start configuration in collision")
        asked = [query.q_goal, *query.alternatives][:max(1, s.max_goals)]
        goals, clearances, rejected = [], [], []
        for q in asked:
            q_goal, clearance, failure, why = self.goal_state(problem, q_start, q)
            if failure is None:
                goals.append(q_goal)
                clearances.append(clearance)
            else:
                rejected.append((failure, why))
        info["goals"] = len(goals)
        info["goals_rejected"] = [why for _, why in rejected]
        if s.wrap_goal:
            info["goal_wrapped"] = bool(goals) and bool(np.any(np.abs(goals[0] - query.q_goal) > 1e-9))
        if not goals:
            return fail(*rejected[0])
        clear_goal = min(clearances)
        margin = max(0.0, min(s.clearance, START_GOAL_MARGIN * clear_start, START_GOAL_MARGIN * clear_goal))
        info["clearance_m"] = margin
        lo, hi = self.bounds(problem, np.array(goals))
        info["base_bounds"] = [lo[akr.base_dofs[:2]].round(3).tolist(), hi[akr.base_dofs[:2]].round(3).tolist()]

        failure, reason = Failure.NO_PATH, ""
        attempt = 0
        while attempt < max(1, s.attempts):
            reserve = min(s.simplify_time, 0.2 * deadline.remaining())
            plan_time = deadline.remaining() - reserve
            if plan_time < MIN_PLAN_TIME and attempt > 0:
                break
            attempt += 1
            out = self._plan_once(problem, q_start, goals, lo, hi, margin, max(plan_time, MIN_PLAN_TIME),
                                  deadline, seed=query.seed * 7919 + attempt)
            info.update({f"attempt{attempt}": out["info"]})
            if out["waypoints"] is None:
                return fail(out["failure"], out["reason"], attempt)
            traj = Trajectory(list(compiled.joint_names), out["waypoints"])
            check = validate(problem, traj)
            if check.success:
                info.update(waypoints=len(traj.waypoints), chain_error=check.checks.get("chain_error", 0.0),
                            time_s=time.perf_counter() - t0)
                return MotionResult(traj, True, iterations=attempt, planning_time_s=time.perf_counter() - t0, info=info)
            failure, reason = check.failure, f"path rejected by the validator: {check.reason}"
            out["info"]["rejected"] = check.reason
            margin *= MARGIN_GROWTH  # start/goal may now be "invalid": OMPL then reports it
            if margin > MARGIN_GROWTH * max(clear_start, clear_goal, s.clearance):
                break
        towards = f" towards {len(goals)} goal configurations" if len(goals) > 1 else ""
        return fail(failure, reason or f"no solution within {budget:.1f} s{towards}", attempt)

    def goal_state(self, problem: MotionProblem, q_start: np.ndarray, q: np.ndarray):
        """A refiner's goal as the planner's goal state and its clearance: wrapped towards
        the start, on the chain manifold, still reaching the task goal, not in collision;
        or why not (``(None, None, failure, reason)``)."""
        akr = problem.akr
        q_goal = np.asarray(q, dtype=float).copy()
        if self.settings.wrap_goal:
            q_goal = wrap_towards(akr, q_goal, q_start)
        if akr.chain_dim > 0:
            q_goal, ok = project(akr, q_goal, tolerance=min(1e-6, self.settings.constraint_tolerance))
            if not ok:
                return None, None, Failure.CHAIN, (f"goal configuration is off the chain manifold "
                                             f"(error {chain_error(akr, q_goal):.3g})")
            if not goal_reached(akr, q_goal, problem.goal):
                return None, None, Failure.GOAL, ("goal configuration misses the task goal once projected onto "
                                                  "the chain manifold")
        clearance = min_clearance(akr.compiled, q_goal)
        if clearance < 0:
            return None, None, Failure.COLLISION, "goal configuration in collision"
        return q_goal, clearance, None, ""

    def _plan_once(self, problem, q_start, goals, lo, hi, margin, plan_time, deadline, seed) -> dict:
        """One OMPL setup and solve towards any of ``goals`` (OMPL goal states: RRT-Connect
        roots a goal tree at each as it samples them); returns waypoints (or None and a
        reason) and stats."""
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        s = self.settings
        akr = problem.akr
        compiled = akr.compiled
        n = akr.nq
        ou.RNG.setSeed(int(seed % 2147483646) + 1)  # OMPL: new generators draw seeds from this
        rv = ob.RealVectorStateSpace(n)
        b = ob.RealVectorBounds(n)
        for i in range(n):
            b.setLow(i, float(lo[i]))
            b.setHigh(i, float(hi[i]))
        rv.setBounds(b)
        constrained = akr.chain_dim > 0
        stats = {"checks": 0, "margin_m": margin}
        lo_t, hi_t = lo - 1e-9, hi + 1e-9

        def valid(state) -> bool:
            stats["checks"] += 1
            q = np.fromiter((state[i] for i in range(n)), dtype=float, count=n)
            if constrained and (np.any(q < lo_t) or np.any(q > hi_t)):
                return False
            return not compiled.in_collision(q, margin)

        if constrained:
            constraint = _ChainConstraint.create(akr, s.constraint_tolerance)
            if s.constrained_space == "atlas":
                space = ob.AtlasStateSpace(rv, constraint)
            else:
                space = ob.ProjectedStateSpace(rv, constraint)
            space.setDelta(float(s.delta))
            if s.constrained_space == "atlas":
                if s.atlas_rho > 0:
                    space.setRho(float(s.atlas_rho))
                if s.atlas_epsilon > 0:
                    space.setEpsilon(float(s.atlas_epsilon))
                if 0 < s.atlas_exploration < 1:
                    space.setExploration(float(s.atlas_exploration))
            si = ob.ConstrainedSpaceInformation(space)
        else:
            constraint = None
            space = rv
            rv.setLongestValidSegmentFraction(float(s.resolution) / max(rv.getMaximumExtent(), 1e-9))
            si = ob.SpaceInformation(rv)
        ss = og.SimpleSetup(si)
        ss.setStateValidityChecker(valid)
        def state(q):
            st = space.allocState()
            if constrained:
                st.copy([float(v) for v in q])
            else:
                for i in range(n):
                    st[i] = float(q[i])
            if constrained and s.constrained_space == "atlas":
                space.anchorChart(st)
            return st

        ss.setStartState(state(q_start))
        goal_states = ob.GoalStates(si)
        for q in goals:
            goal_states.addState(state(q))
        ss.setGoal(goal_states)
        planner = og.RRTConnect(si)
        if s.range > 0:
            planner.setRange(float(s.range))
        elif constrained and s.constrained_space == "atlas":
            planner.setRange(space.getRho_s())
        ss.setPlanner(planner)
        t = time.perf_counter()
        status = ss.solve(ob.timedPlannerTerminationCondition(float(plan_time)))
        stats["plan_s"] = time.perf_counter() - t
        stats["status"] = str(status)
        if constraint is not None:
            stats["constraint_calls"] = constraint.calls
        if not ss.haveExactSolutionPath():
            if str(status) in ("Invalid start state", "Invalid goal state"):
                kind, why = Failure.COLLISION, str(status).lower() + f" (clearance {margin:.3g} m)"
            else:
                kind, why = (Failure.TIMEOUT if deadline.expired() else Failure.NO_PATH,
                             f"no solution within {plan_time:.1f} s")
            return {"waypoints": None, "failure": kind, "reason": f"{why} (OMPL: {status})", "info": stats}
        t = time.perf_counter()
        simplify = min(s.simplify_time, max(0.0, deadline.remaining()))
        if simplify > 0:
            ss.simplifySolution(float(simplify))
        stats["simplify_s"] = time.perf_counter() - t
        path = ss.getSolutionPath()
        stats["path_states"] = path.getStateCount()
        path.interpolate(int(max(s.waypoints, 2)))
        W = np.array([[st[i] for i in range(n)] for st in path.getStates()], dtype=float)
        W = np.clip(W, lo, hi)
        stats["goal_reached"] = k = int(np.argmin([np.max(np.abs(W[-1] - q)) for q in goals]))
        W[0], W[-1] = q_start, goals[k]
        if constrained:
            W[1:-1] = np.array([project(akr, q)[0] for q in W[1:-1]]).reshape(-1, n)
            W, worst = densify(akr, W, s.chord_tolerance)
            W[0] = q_start
            stats["chord_error"] = worst
        stats["waypoints"] = len(W)
        return {"waypoints": W, "failure": None, "reason": "", "info": stats}
