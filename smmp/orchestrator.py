"""Plans a problem: task plan, then for each action goal selection, motion, validation.

The orchestrator only wires components (chosen by a :class:`~smmp.stack.Stack`); every
algorithm lives behind a plugin interface. Sequential semantics: the first failing
action ends the plan, and its reason is the plan's reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from smmp.actions import ActionSpec, PlanningSettings, apply_action, build_action_problem
from smmp.errors import SmmpError
from smmp.ik import base_seeder
from smmp.kinematics.akr import build_robot_akr
from smmp.kinematics.collision import close_pairs
from smmp.metrics import arm_effort, base_effort
from smmp.motion import Deadline, Trajectory
from smmp.refine import GoalRequest
from smmp.validate import validate
from smmp.world import WorldState, initial_world, static_geometry

START_CLEARANCE = 0.05  # m: sampled starts keep this distance from every obstacle
START_TRIES = 2000


@dataclass
class StepRecord:
    action: str
    success: bool
    failure_reason: str = ""
    timings: dict = field(default_factory=dict)
    base_effort_m: float = 0.0
    arm_effort_rad: float = 0.0
    trajectory: Trajectory | None = None
    info: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "action": self.action, "success": self.success, "failure_reason": self.failure_reason,
            "timings": {k: round(v, 6) for k, v in self.timings.items()},
            "base_effort_m": self.base_effort_m, "arm_effort_rad": self.arm_effort_rad,
            "info": self.info, "trajectory": self.trajectory.to_dict() if self.trajectory else None,
        }


@dataclass
class PlanResult:
    problem: str
    method: str
    seed: int
    start: tuple[float, float, float]
    success: bool = False
    failure_reason: str = ""
    planning_time_s: float = 0.0
    base_effort_m: float = 0.0
    arm_effort_rad: float = 0.0
    actions: list[str] = field(default_factory=list)
    task_plan: dict = field(default_factory=dict)
    stack: dict = field(default_factory=dict)
    steps: list[StepRecord] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {
            "problem": self.problem, "method": self.method, "seed": self.seed,
            "start": list(self.start), "success": self.success, "failure_reason": self.failure_reason,
            "planning_time_s": round(self.planning_time_s, 6), "base_effort_m": self.base_effort_m,
            "arm_effort_rad": self.arm_effort_rad, "actions": self.actions, "task_plan": self.task_plan,
            "stack": self.stack, "steps": [s.to_dict() for s in self.steps],
        }


def _clear_of_obstacles(compiled, q, margin: float) -> bool:
    """No robot link within ``margin`` of a static obstacle (self pairs are not asked)."""
    res = close_pairs(compiled, q, margin)
    return not np.any(compiled.static_pair_mask()[res.pair_ids])


def sample_start(problem, rng: np.random.Generator) -> tuple[float, float, float]:
    """A collision-free start base pose from the problem's start region (arm at home)."""
    robot = problem.robot
    world = initial_world(problem, (0.0, 0.0, 0.0))
    akr = build_robot_akr(robot, static=static_geometry(problem, world))
    for _ in range(START_TRIES):
        pose = problem.start.sample(rng)
        q = akr.named_q(world.with_robot(dict(zip(("base_x", "base_y", "base_yaw"), pose))).robot)
        if not akr.compiled.in_collision(q, 0.0) and _clear_of_obstacles(akr.compiled, q, START_CLEARANCE):
            return pose
    raise SmmpError(f"{problem.scene_file}: start: no collision-free base pose found in {START_TRIES} samples")


def action_request(problem, actions: list[ActionSpec], i: int, world: WorldState, seed: int,
                   settings: PlanningSettings, deadline: Deadline, depth: int = 0):
    """The motion problem of action ``i`` in ``world`` and the refiner's request for it.

    ``request.next_request(q)`` builds (lazily) the request of action ``i + 1`` in the world
    that ending action ``i`` at ``q`` leads to; look-ahead requests draw their own seeded
    random numbers, so looking ahead never changes what the current action samples.
    """
    ap = build_action_problem(problem, world, actions[i], settings, seed=seed * 1000 + i)
    mp = ap.problem
    seeder = base_seeder(mp.akr, mp.q_start, ap.target_xy, ap.seed_reach, ap.fixed, free_pose=ap.base_free,
                         near=ap.carried_base)

    def next_request(q: np.ndarray):
        if i + 1 >= len(actions):
            return None
        after = apply_action(problem, world, ap, q)
        return action_request(problem, actions, i + 1, after, seed, settings, deadline, depth + 1)[1]

    rng = np.random.default_rng([seed, i, depth])
    return ap, GoalRequest(mp, seeder, rng, ap.weights, deadline, next_request)


ALIKE_BASE_M = 0.25  # goals whose bases are this close ...
ALIKE_YAW_RAD = 0.5  # ... and this alike in heading count as the same choice


def _alike(q: np.ndarray, ref: np.ndarray, akr) -> bool:
    b = akr.base_dofs
    close = np.linalg.norm(q[b[:2]] - ref[b[:2]]) < ALIKE_BASE_M
    if len(b) > 2:
        d = (q[b[2]] - ref[b[2]] + np.pi) % (2 * np.pi) - np.pi
        close = close and abs(d) < ALIKE_YAW_RAD
    return bool(close)


def _attempt(problem, ap, backend, initialiser, q_goal, budget: float) -> tuple[StepRecord, object]:
    """Plan and validate one action towards ``q_goal`` within ``budget`` seconds."""
    mp = ap.problem
    mp.q_goal = q_goal
    mp.time_budget = budget
    t0 = time.perf_counter()
    result = backend.solve(mp, initialiser)
    t1 = time.perf_counter()
    check = validate(mp, result.trajectory)
    t2 = time.perf_counter()
    step = StepRecord(str(ap.spec), check.success, timings={"motion_s": t1 - t0, "validate_s": t2 - t1})
    step.trajectory = result.trajectory
    step.info = {"backend": {"success": result.success, "reason": result.reason,
                             "iterations": result.iterations, **result.info},
                 "validation": check.checks}
    if result.trajectory is not None:
        W = result.trajectory.waypoints
        step.base_effort_m = base_effort(W, np.asarray(mp.akr.base_dofs[:2]))
        step.arm_effort_rad = arm_effort(W, np.asarray(mp.akr.arm_dofs))
    if not check.success:
        step.failure_reason = check.reason if result.success or not result.reason else f"{result.reason} ({check.reason})"
    return step, result


def plan_actions(problem, stack, registry, actions: list[ActionSpec], world: WorldState, seed: int,
                 settings: PlanningSettings, progress: Callable[[str], None] | None = None) -> list[StepRecord]:
    """Plan the actions in order. When an action's motion fails, its next-ranked goals are
    tried (``settings.goal_tries`` in all); when none works, the previous action is
    re-planned to its next goal (at most ``settings.backtracks`` times per plan). Every
    attempt gets at most ``settings.time_budget`` seconds, and all attempts together at most
    that per action of the plan."""
    refiner = stack.create(registry, "refiner")
    initialiser = stack.create(registry, "initialiser")
    backend = stack.create(registry, "motion_backend")
    deadline = Deadline(settings.time_budget * max(1, len(actions)))
    worlds = [world]
    steps: list[StepRecord] = []
    pending: dict[int, list] = {}  # action index -> goals not tried yet
    spent: dict[int, dict] = {}  # action index -> accumulated timings of every attempt
    backtracks = 0
    i = 0
    while i < len(actions):
        if progress:
            progress(f"[{i + 1}/{len(actions)}] {actions[i]}")
        t0 = time.perf_counter()
        ap, request = action_request(problem, actions, i, worlds[i], seed, settings, Deadline(settings.time_budget))
        t1 = time.perf_counter()
        if i not in pending:
            pending[i] = list(refiner.select_goals(request))
        t2 = time.perf_counter()
        acc = spent.setdefault(i, {"build_s": 0.0, "refine_s": 0.0, "motion_s": 0.0, "validate_s": 0.0})
        acc["build_s"] += t1 - t0
        acc["refine_s"] += t2 - t1
        step, result, tried, had_goals = None, None, 0, bool(pending[i])
        while pending[i] and tried < settings.goal_tries and not deadline.expired():
            tried += 1
            budget = min(settings.time_budget, deadline.remaining())
            step, result = _attempt(problem, ap, backend, initialiser, pending[i].pop(0), budget)
            acc["motion_s"] += step.timings["motion_s"]
            acc["validate_s"] += step.timings["validate_s"]
            if step.success:
                break
        if step is None:
            reason = ("timeout: the plan's time budget is spent" if had_goals else
                      "no IK goal: no valid goal configuration found" if acc["motion_s"] == 0
                      else "no IK goal: every goal configuration was tried")
            step = StepRecord(str(actions[i]), False, reason)
        step.timings = dict(acc)
        step.info["goals_tried"] = tried
        step.info["backtracks"] = backtracks
        del steps[i:]
        steps.append(step)
        if step.success:
            del worlds[i + 1:]
            worlds.append(apply_action(problem, worlds[i], ap, result.trajectory.waypoints[-1]))
            i += 1
            continue
        if i > 0 and backtracks < settings.backtracks and not deadline.expired():
            # the previous action ends elsewhere; goals like the one that led here would lead
            # to the same local minima (the paper's argument for down-sampling), so skip them
            failed_at = steps[i - 1].trajectory.waypoints[-1]
            pending[i - 1] = [q for q in pending.get(i - 1, []) if not _alike(q, failed_at, ap.problem.akr)]
            if pending[i - 1]:
                backtracks += 1
                pending.pop(i, None)  # this action is sampled afresh in the new world
                i -= 1
                continue
        break
    return steps


def plan_problem(problem, stack, registry, seed: int = 0, start=None, settings: PlanningSettings | None = None,
                 actions: list[ActionSpec] | None = None, task_plan: dict | None = None,
                 progress: Callable[[str], None] | None = None) -> PlanResult:
    """Plan ``problem`` with ``stack``; ``start`` (x, y, yaw) defaults to a seeded sample."""
    settings = settings or PlanningSettings()
    rng = np.random.default_rng(seed)
    start = tuple(float(v) for v in (start if start is not None else sample_start(problem, rng)))
    t0 = time.perf_counter()
    result = PlanResult(problem.name, stack.name, seed, start, stack=stack.to_dict(), task_plan=task_plan or {})
    if actions is None:
        raise SmmpError(f"{problem.scene_file}: no actions to plan")
    result.actions = [str(a) for a in actions]
    world = initial_world(problem, start)
    result.steps = plan_actions(problem, stack, registry, actions, world, seed, settings, progress)
    result.planning_time_s = time.perf_counter() - t0 + float((task_plan or {}).get("time_s", 0.0))
    result.base_effort_m = float(sum(s.base_effort_m for s in result.steps))
    result.arm_effort_rad = float(sum(s.arm_effort_rad for s in result.steps))
    result.success = len(result.steps) == len(actions) and all(s.success for s in result.steps)
    failed = [s for s in result.steps if not s.success]
    result.failure_reason = f"{failed[0].action}: {failed[0].failure_reason}" if failed else ""
    return result
