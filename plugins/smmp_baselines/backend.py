"""The ``bl1`` and ``bl2`` motion backends: base first, then the arm (paper, "Comparisons
with Baselines"; docs/reference-setup.md, "Baselines").

Both plan the mobile base and the manipulator separately, never in the joint A-Space:

* **reach** (``pick-akr``): A* on the base occupancy grid from the current base pose to the
  base goal the ``region`` refiner sampled from the ``reach`` region, smoothed by
  trajectory optimisation of the base alone (the arm fixed at its current pose, robot
  links vs the static scene); then the arm alone, base fixed, from its current pose to the
  IK solution at the handle (trajectory optimisation of the arm joints, all collision
  pairs).
* **open** (``place-akr`` with a joint goal, the handle held): the base path from the
  current base pose to the base goal sampled from the ``final`` region (A* + smoothing,
  base links vs the static scene, the arm's pose left to IK); then walk its waypoints,
  advancing the object joint and solving the arm IK to the handle at each (base and
  object joint fixed, ``ik_attempts`` attempts: the previous arm pose first, then random
  seeds; the nearest acceptable solution wins). The walk ends at the last waypoint or
  once the object joint is within ``stop_fraction`` of the goal's tolerance.

  - **BL1** advances the object joint by a fixed ``(target - start) / steps`` and accepts
    an arm pose that is clear of the environment (static obstacles and itself); it does
    not model collisions between the robot and the object it manipulates.
  - **BL2** advances by ``(target - current) / remaining``, requires the arm pose to be
    clear of everything including the manipulated object, and when no such pose holds
    the handle, nudges the object joint in tenths of the step (``nudges`` times at most,
    ``nudge_attempts`` IK attempts each).

  When no acceptable arm pose exists the walk stops there and the backend reports
  ``no-ik`` with the partial trajectory (the end effector cannot stay on the handle).
* **carry and place** (``place-akr`` with a pose goal: a rigid object onto its support, a
  tool's tip to its target): the base path from the current base pose to the base goal
  with the arm holding the object as it is (A* + smoothing, the robot and the object it
  holds vs the static scene, resting contact with the goal's support allowed); then the
  arm alone, base fixed, places it: trajectory optimisation of the arm joints against
  every pair, from the carrying pose to the refiner's IK solution. BL1 models neither the
  load's pairs; BL2 does, and where that motion collides it optimises the arm joints of
  every waypoint along the fixed base path (per-waypoint collision avoidance of the
  manipulator and the load, as the paper describes BL2). An object whose root
  keeps a chain constraint while held (a ``planar`` root pushed along the floor) is
  placed by arm IK at every waypoint instead (base fixed), along the straight line of its
  goal link from where the base left it to its goal pose, so that the chain holds.

The same motions serve every object kind: a pick of a rigid object or a tool is a reach;
a tool driving an articulated object (a tool grasp: the tool part of the robot, the object
attached at its tip) is an opening walk whose chain runs through the tool.

The trajectory is expressed in the action's AKR (base, arm and object joints, in AKR
order) so the strict validator judges it like any other method's: densely checked
collisions (robot vs the door or drawer included, for BL1 as well), the chain constraint
between the waypoints (an IK branch switch between two waypoints shows up as the end
effector leaving the handle) and the goal.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smmp.basegrid import astar, resample_path
from smmp.goals import joint_indices
from smmp.ik import IKSettings, solve_ik
from smmp.motion import (Deadline, Failure, JointGoal, MotionProblem, MotionQuery, MotionResult, PoseGoal, Trajectory,
                         failed)
from smmp.optim.rows import dense_hits
from smmp.validate import colliding_pair_ids, sampling_resolution

from smmp_baselines.smoothing import smooth_dofs
from smmp_baselines.steps import walk

VARIANTS = ("bl1", "bl2")


@dataclass
class BaselineSettings:
    variant: str = "bl1"
    waypoints: int = 30  # base waypoints: the reach path and the opening walk (n steps = waypoints - 1)
    arm_waypoints: int = 15  # the arm's reach to the handle, or its placing motion
    ik_attempts: int = 200  # per opening step (authors: 200)
    accept_within: float = 0.25  # rad: an IK solution this close to the previous arm pose ends the attempts
    nudges: int = 100  # BL2: object-joint nudges per step (authors: up to 100)
    nudge_attempts: int = 20  # BL2: IK attempts per nudge
    clearance: float = 0.0  # m: an arm pose must keep this distance from what it checks against (the validator: 0)
    stop_fraction: float = 0.5  # stop the walk once the object joint is within this fraction of the goal tolerance
    smooth: bool = True  # smooth the A* base path by trajectory optimisation
    smooth_iterations: int = 50
    safety_distance: float = 0.0  # d_safe of the smoothing; <= 0: the problem's
    snap_radius: float = 0.45  # A*: start/goal in a blocked cell snap to a free cell this close

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise ValueError(f"baselines: variant must be one of {VARIANTS}")
        if self.waypoints < 2 or self.arm_waypoints < 2:
            raise ValueError("baselines: waypoints and arm_waypoints must be >= 2")


class _Failure(Exception):
    def __init__(self, failure: Failure, reason: str, W: np.ndarray | None = None):
        super().__init__(reason)
        self.failure = failure
        self.reason = reason
        self.W = W


class BaselineBackend:
    """``MotionBackend`` of BL1 / BL2 (see the module docstring)."""

    def __init__(self, variant: str = "bl1", **params):
        self.settings = BaselineSettings(variant=variant, **params)

    # -- helpers -----------------------------------------------------------------------
    def _d_safe(self, problem: MotionProblem) -> float:
        s = self.settings
        return s.safety_distance if s.safety_distance > 0 else problem.safety_distance

    @staticmethod
    def _robot_links(akr) -> set[str]:
        obj = set(akr.obj.tree.links) if akr.obj is not None else set()
        statics = set(akr.compiled.static_names)
        return {o for o in akr.compiled.geom_owner if o not in statics and o not in obj}

    def _modelled(self, akr) -> np.ndarray:
        """Mask of the pairs the variant models: BL2 every pair; BL1 none of the
        manipulated object's (it does not model the object it manipulates)."""
        c = akr.compiled
        if self.settings.variant != "bl1" or akr.obj is None:
            return np.ones(len(c.pair_names), bool)
        obj = set(akr.obj.tree.links)
        return np.array([a not in obj and b not in obj for a, b in c.pair_names], bool)

    def _acceptable(self, problem: MotionProblem):
        """Whether an arm pose is acceptable: clear by ``clearance`` of what the variant
        models (BL1: the environment and itself; BL2: everything, the manipulated object
        included); resting contact with a placement's support as the validator allows."""
        c = problem.akr.compiled
        modelled = self._modelled(problem.akr)
        clearance, resting = self.settings.clearance, problem.resting_pairs

        def acceptable(q) -> bool:
            if not c.in_collision(q, clearance):
                return True
            if resting and clearance <= 0:
                ids = colliding_pair_ids(c, q, resting)
                if ids is None:
                    return True
            else:
                ids = c.colliding_pair_ids(q, clearance)
            return not any(modelled[k] for k in ids)

        return acceptable

    @staticmethod
    def _base_links(akr) -> set[str]:
        """The robot's base body: its root link and every link fixed to it."""
        tree = akr.tree
        out, todo = set(), [akr.base_link]
        while todo:
            link = todo.pop()
            out.add(link)
            todo.extend(j.child for j in tree.child_joints(link) if j.type == "fixed")
        return out

    def _clear(self, problem: MotionProblem, W: np.ndarray, pairs: np.ndarray | None = None) -> bool:
        """No collision on ``pairs`` (default: all) at the validator's dense samples."""
        return not dense_hits(problem.akr.compiled, W, sampling_resolution(self._d_safe(problem)), pairs=pairs,
                              resting=problem.resting_pairs)

    def _base_path(self, problem: MotionProblem, q_from: np.ndarray, base_goal: np.ndarray, pairs: np.ndarray,
                   deadline: Deadline, info: dict, what: str, keep_clear: bool = False) -> np.ndarray:
        """A* + smoothing of the base from ``q_from`` to ``base_goal``; other DoFs as in ``q_from``.
        The smoothed path replaces A*'s when the optimiser ends feasible, or (``keep_clear``)
        when it is at least collision-free on ``pairs``: the ends of a carry may lie closer
        than d_safe to the scene (an object set on its stand), which no optimiser can change."""
        akr = problem.akr
        s = self.settings
        bd = np.asarray(akr.base_dofs)
        T = s.waypoints
        W = np.repeat(np.asarray(q_from, float)[None], T, axis=0)
        a, b = q_from[bd[:2]], np.asarray(base_goal, float)[:2]
        if problem.scene.grid is not None:
            path = astar(problem.scene.grid, a, b, snap_radius=s.snap_radius, shortcut=True)
            if path is None:
                raise _Failure(Failure.NO_PATH, f"no-base-path: A* found no base path for the {what} "
                               f"({a[0]:.2f}, {a[1]:.2f}) -> ({b[0]:.2f}, {b[1]:.2f})", W[:1])
            W[:, bd[:2]] = resample_path(path.points, T)
            info[f"{what}_astar_length_m"] = round(float(path.length), 4)
        else:
            W[:, bd[:2]] = np.linspace(a, b, T)
        if len(bd) > 2:
            W[:, bd[2:]] = np.linspace(q_from[bd[2:]], np.asarray(base_goal, float)[2:], T)
        W[0] = q_from
        if s.smooth and T > 2:
            r = smooth_dofs(akr, W, bd, pairs, d_safe=self._d_safe(problem), max_iterations=s.smooth_iterations,
                            time_limit=min(10.0, max(0.1, 0.3 * deadline.remaining())),
                            resting=problem.resting_pairs)
            keep = r.feasible or (keep_clear and self._clear(problem, r.waypoints, pairs))
            info[f"{what}_smoothing"] = {"status": r.status, "feasible": r.feasible, "kept": keep,
                                         "iterations": r.iterations, "max_violation": round(float(r.max_violation), 6)}
            if keep:
                W = r.waypoints
        W[0] = q_from
        return W

    # -- the backend -------------------------------------------------------------------
    def solve(self, problem: MotionProblem, query: MotionQuery, initialiser=None) -> MotionResult:
        t0 = time.perf_counter()
        deadline = Deadline(query.time_budget)
        info: dict = {"baseline": self.settings.variant}
        try:
            if problem.akr.obj is None:
                W = self._reach(problem, query, deadline, info)
            elif isinstance(problem.goal, JointGoal):
                W = self._open(problem, query, deadline, info)
            else:
                W = self._carry(problem, query, deadline, info)
        except _Failure as f:
            traj = None if f.W is None else Trajectory(problem.joint_names, f.W)
            return failed(f.failure, f.reason, traj, planning_time_s=time.perf_counter() - t0, info=info)
        return MotionResult(Trajectory(problem.joint_names, W), True, planning_time_s=time.perf_counter() - t0,
                            info=info)

    def _reach(self, problem: MotionProblem, query: MotionQuery, deadline: Deadline, info: dict) -> np.ndarray:
        """Base to the base goal (arm as it is; robot links vs the static scene), then the arm."""
        akr = problem.akr
        bd = np.asarray(akr.base_dofs)
        pairs = akr.compiled.static_pair_mask(self._robot_links(akr))
        W1 = self._base_path(problem, problem.q_start, np.asarray(query.q_goal, float)[bd], pairs, deadline, info,
                             "base")
        return np.vstack([W1, self._arm_motion(problem, W1, query, deadline, info)[1:]])

    def _carry(self, problem: MotionProblem, query: MotionQuery, deadline: Deadline, info: dict) -> np.ndarray:
        """Base to the base goal carrying the object (the arm holding it as it is; the robot
        and the object vs the static scene), then the arm places it."""
        akr = problem.akr
        bd = np.asarray(akr.base_dofs)
        # the robot and (BL2) the object it carries against the static scene
        pairs = akr.compiled.static_pair_mask() & self._modelled(akr)
        base_goal = np.asarray(query.q_goal, float)[bd]
        W1 = self._base_path(problem, problem.q_start, base_goal, pairs, deadline, info, "carry", keep_clear=True)
        if self.settings.variant == "bl2" and akr.chain_dim == 0 and not info.get("carry_smoothing", {}).get(
                "kept", True):
            # the load or the arm as it is cannot clear the scene along any base path: smooth the
            # base body's path alone; the arm is optimised along it below
            W1 = self._base_path(problem, problem.q_start, base_goal, akr.compiled.static_pair_mask(self._base_links(akr)),
                                 deadline, info, "carry_base", keep_clear=True)
        if akr.chain_dim > 0:
            return np.vstack([W1, self._place_walk(problem, W1[-1], query, deadline, info)[1:]])
        W = np.vstack([W1, self._arm_motion(problem, W1, query, deadline, info)[1:]])
        if self.settings.variant == "bl1":
            return W
        # BL2 optimises the arm (and with it the load) along the base path where the arm as
        # it is collides: the base path stays, the arm joints of every waypoint are free
        hits = dense_hits(akr.compiled, W, sampling_resolution(self._d_safe(problem)), resting=problem.resting_pairs)
        if not hits or deadline.expired():
            return W
        ad = np.asarray(akr.arm_dofs)
        r = smooth_dofs(akr, W, ad, np.ones(len(akr.compiled.pair_names), bool), d_safe=self._d_safe(problem),
                        max_iterations=self.settings.smooth_iterations,
                        time_limit=min(10.0, max(0.1, deadline.remaining())), resting=problem.resting_pairs)
        # the goal configuration keeps only the goal margin (2 cm), less than d_safe: the
        # optimised motion is kept when it is feasible or at least collision-free
        clear = r.feasible or self._clear(problem, r.waypoints)
        info["carry_arm_optimisation"] = {"colliding_segments": len(hits), "status": r.status, "feasible": r.feasible,
                                          "collision_free": clear, "iterations": r.iterations,
                                          "max_violation": round(float(r.max_violation), 6)}
        return r.waypoints if clear else W

    def _arm_motion(self, problem: MotionProblem, W1: np.ndarray, query: MotionQuery, deadline: Deadline,
                    info: dict) -> np.ndarray:
        """The arm alone, base fixed where ``W1`` ends, to the goal's arm pose: optimised over
        the arm joints against every pair the variant models (resting contact allowed)."""
        akr = problem.akr
        s = self.settings
        ad = np.asarray(akr.arm_dofs)
        q_mid = W1[-1]
        q_end = q_mid.copy()
        q_end[ad] = np.asarray(query.q_goal, float)[ad]
        sl = np.linspace(0.0, 1.0, s.arm_waypoints)[:, None]
        W2 = (1 - sl) * q_mid[None] + sl * q_end[None]
        if deadline.expired():
            raise _Failure(Failure.TIMEOUT, "timeout: after the base path, before the arm", W1)
        r = smooth_dofs(akr, W2, ad, self._modelled(akr), d_safe=self._d_safe(problem),
                        max_iterations=s.smooth_iterations, time_limit=min(10.0, max(0.1, deadline.remaining())),
                        resting=problem.resting_pairs)
        info["arm_smoothing"] = {"status": r.status, "feasible": r.feasible, "iterations": r.iterations,
                                 "max_violation": round(float(r.max_violation), 6)}
        return r.waypoints if r.feasible else W2

    def _place_walk(self, problem: MotionProblem, q_mid: np.ndarray, query: MotionQuery, deadline: Deadline,
                    info: dict) -> np.ndarray:
        """Place an object whose root keeps a chain constraint: the goal link's pose goes in
        a straight line (SE(3) geodesic) from where it is at ``q_mid`` to the goal pose, and
        at each of ``arm_waypoints`` the arm IK (base fixed, the previous pose as the seed)
        holds it there with the chain (the refiner's goal configuration only placed the base)."""
        akr = problem.akr
        s = self.settings
        goal = problem.goal
        ad = np.asarray(akr.arm_dofs)
        acceptable = self._acceptable(problem)
        rng = np.random.default_rng([int(query.seed), 12])
        A = pin.SE3(akr.compiled.link_pose(q_mid, goal.link))
        B = pin.SE3(np.asarray(goal.pose, float))
        if goal.position_only:
            B = pin.SE3(A.rotation, B.translation)
        out, q = [q_mid], q_mid.copy()
        n = s.arm_waypoints - 1
        for k in range(1, n + 1):
            if deadline.expired():
                raise _Failure(Failure.TIMEOUT, f"timeout: placing walk at waypoint {k}/{n}", np.array(out))
            T = pin.SE3.Interpolate(A, B, k / n).homogeneous
            step_goal = PoseGoal(goal.link, T, goal.tolerance, goal.angle_tolerance, goal.position_only)
            sol = self._arm_ik(akr, step_goal, q, q[ad], s.ik_attempts, acceptable, rng)
            if sol is None:
                info["place_walk"] = {"steps_done": k - 1, "steps": n}
                what = "clear of the environment" if s.variant == "bl1" else "collision-free"
                raise _Failure(Failure.NO_IK, f"no-ik: no {what} arm pose holds {goal.link} on its way to the goal "
                               f"at waypoint {k}/{n}", np.array(out))
            out.append(sol)
            q = sol
        info["place_walk"] = {"steps_done": n, "steps": n}
        return np.array(out)

    def _arm_ik(self, akr, goal, q_template: np.ndarray, prev_arm: np.ndarray, attempts: int, ok,
                rng) -> np.ndarray | None:
        """The acceptable arm pose reaching ``goal`` (None: the object joints where
        ``q_template`` has them, the chain holding the handle) nearest ``prev_arm``; base
        and object fixed, the previous pose first, then random seeds."""
        s = self.settings
        ad = np.asarray(akr.arm_dofs)
        lo, hi = akr.compiled.lower[ad], akr.compiled.upper[ad]
        active = np.zeros(akr.nq, bool)
        active[ad] = True
        if goal is None:
            od = np.asarray(akr.object_dofs)
            goal = JointGoal(tuple(akr.compiled.joint_names[i] for i in od), tuple(q_template[od]), 1e-9)
        best, best_d = None, np.inf
        for a in range(attempts):
            q0 = q_template.copy()
            q0[ad] = prev_arm if a == 0 else rng.uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi))
            q, conv = solve_ik(akr, goal, q0, IKSettings(), active=active)
            if not conv or not ok(q):
                continue
            d = float(np.linalg.norm(q[ad] - prev_arm))
            if d < best_d:
                best, best_d = q, d
            if np.max(np.abs(q[ad] - prev_arm)) <= s.accept_within:
                break
        return best

    def _open(self, problem: MotionProblem, query: MotionQuery, deadline: Deadline, info: dict) -> np.ndarray:
        akr = problem.akr
        s = self.settings
        goal = problem.goal
        c = akr.compiled
        bd, ad = np.asarray(akr.base_dofs), np.asarray(akr.arm_dofs)
        gi = joint_indices(akr, goal.joints)
        target = np.asarray(goal.values, float)
        q0, qg = np.asarray(problem.q_start, float), np.asarray(query.q_goal, float)
        W = self._base_path(problem, q0, qg[bd], akr.compiled.static_pair_mask(self._base_links(akr)),
                            deadline, info, "base")
        T = len(W)
        steps = T - 1
        rng = np.random.default_rng([int(query.seed), 11])
        acceptable = self._acceptable(problem)

        state = {"prev": q0.copy()}

        def solve(k: int, value: np.ndarray, nudge: bool):
            prev = state["prev"]
            q = prev.copy()
            q[bd] = W[k, bd]
            q[gi] = value
            sol = self._arm_ik(akr, None, q, prev[ad], s.nudge_attempts if nudge else s.ik_attempts, acceptable, rng)
            if sol is not None:
                state["prev"] = sol
            return sol

        res = walk(s.variant, q0[gi], target, steps, solve, nudges=s.nudges,
                   tolerance=s.stop_fraction * goal.tolerance, lower=c.lower[gi], upper=c.upper[gi],
                   expired=deadline.expired)
        out = np.array([q0] + res.solutions)
        jumps = np.max(np.abs(np.diff(out[:, ad], axis=0)), axis=1) if len(out) > 1 else np.zeros(0)
        info["walk"] = {"steps_done": len(res.solutions), "steps": steps, "nudges": res.nudges,
                        "nudged_steps": res.nudged_steps,
                        "arm_jumps": int(np.sum(jumps > s.accept_within)),
                        "max_arm_jump_rad": round(float(np.max(jumps, initial=0.0)), 4)}
        if res.failed_at is not None:
            k = res.failed_at
            if res.timed_out:
                raise _Failure(Failure.TIMEOUT, f"timeout: opening walk at waypoint {k}/{steps} after {query.time_budget:g} s "
                               f"({res.nudges} nudges)", out)
            value = res.values[-1] if res.values else q0[gi]
            names = ", ".join(f"{c.joint_names[i]}={v:.3f}" for i, v in zip(gi, value))
            what = "clear of the environment" if s.variant == "bl1" else "collision-free"
            raise _Failure(Failure.NO_IK, f"no-ik: no {what} arm pose holds the handle at waypoint {k}/{steps} "
                           f"(from {names})", out)
        return out
