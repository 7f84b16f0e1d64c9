"""Plans a task plan's actions in order: for each, goal selection, motion, validation.

:class:`smmp.Planner` calls it with the stack's components; every algorithm lives behind a
plugin interface. Sequential semantics: the first failing action (after its goal
fall-backs and backtracking) ends the plan, and its reason is the plan's reason. Here too
live the records a plan leaves: :class:`StepRecord` per action, :class:`PlanResult`.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from smmp import angles
from smmp.actions import ActionProblem, PlanningSettings, apply_action, build_action_problem
from smmp.binding import Action
from smmp.errors import SmmpError
from smmp.ik import base_seeder
from smmp.kinematics.akr import build_robot_akr
from smmp.kinematics.collision import close_pairs
from smmp.metrics import arm_effort, base_effort
from smmp.motion import Deadline, Failure, MotionProblem, MotionQuery, MotionResult, Trajectory
from smmp.refine import GoalRequest, GoalSelection
from smmp.validate import validate
from smmp.world import WorldState, base_pose_values, initial_world, static_geometry

START_CLEARANCE = 0.05  # m: sampled starts keep this distance from every obstacle
START_TRIES = 2000


RESULT_VERSION = 1  # of the result file's layout (PlanResult.to_dict)


@dataclass(frozen=True, eq=False)
class StepRecord:
    """How one action went: success or a :class:`Failure` kind with its text, the time
    spent per stage, efforts, the trajectory (when there is one), the components' info
    (``info["traceback"]`` when a component raised) and the documented fallbacks the
    components reported (:attr:`smmp.motion.InitialGuess.fallback`), over every attempt."""

    action: Action
    success: bool
    failure: Failure | None = None
    failure_reason: str = ""
    timings: Mapping[str, float] = field(default_factory=dict)
    base_effort_m: float = 0.0
    arm_effort_rad: float = 0.0
    trajectory: Trajectory | None = None
    info: Mapping[str, Any] = field(default_factory=dict)
    fallbacks: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        return {
            "action": str(self.action), "verb": self.action.verb, "object": self.action.object,
            "param": self.action.param, "success": self.success,
            "failure": self.failure.value if self.failure else None, "failure_reason": self.failure_reason,
            "timings": {k: round(v, 6) for k, v in self.timings.items()},
            "base_effort_m": self.base_effort_m, "arm_effort_rad": self.arm_effort_rad,
            "info": dict(self.info), "fallbacks": list(self.fallbacks),
            "trajectory": self.trajectory.to_dict() if self.trajectory else None,
        }


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A whole plan: the problem (name, folder, content hash), the stack, the start, every
    action's :class:`StepRecord` and the totals. ``failure`` is the first failed step's kind."""

    problem: str
    problem_path: str
    problem_hash: str
    method: str
    seed: int
    start: tuple[float, float, float] | None
    success: bool
    failure: Failure | None = None
    failure_reason: str = ""
    planning_time_s: float = 0.0
    base_effort_m: float = 0.0
    arm_effort_rad: float = 0.0
    actions: tuple[Action, ...] = ()
    task_plan: Mapping[str, Any] = field(default_factory=dict)
    stack: Mapping[str, Any] = field(default_factory=dict)
    steps: tuple[StepRecord, ...] = ()

    @property
    def failure_kind(self) -> str:
        """``verb: kind`` of the first failed action (``task-plan`` before any), or empty:
        the label a benchmark counts."""
        if self.success or self.failure is None:
            return ""
        failed_steps = [s for s in self.steps if not s.success]
        return f"{failed_steps[0].action.verb}: {self.failure.value}" if failed_steps else self.failure.value

    def to_dict(self) -> dict:
        return {
            "version": RESULT_VERSION,
            "problem": self.problem, "problem_path": self.problem_path, "problem_hash": self.problem_hash,
            "method": self.method, "seed": self.seed,
            "start": list(self.start) if self.start is not None else None, "success": self.success,
            "failure": self.failure.value if self.failure else None, "failure_kind": self.failure_kind,
            "failure_reason": self.failure_reason, "planning_time_s": round(self.planning_time_s, 6),
            "base_effort_m": self.base_effort_m, "arm_effort_rad": self.arm_effort_rad,
            "actions": [str(a) for a in self.actions], "task_plan": dict(self.task_plan),
            "fallbacks": [{"action": str(s.action), "verb": s.action.verb, "fallback": f}
                          for s in self.steps for f in s.fallbacks],
            "stack": dict(self.stack), "steps": [s.to_dict() for s in self.steps],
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
        q = akr.named_q(world.with_robot(base_pose_values(pose)).robot)
        if not akr.compiled.in_collision(q, 0.0) and _clear_of_obstacles(akr.compiled, q, START_CLEARANCE):
            return pose
    raise SmmpError(f"{problem.scene_file}: start: no collision-free base pose found in {START_TRIES} samples")


def _seed_pose_test(mp: MotionProblem):
    """Which base poses may seed IK: the base box overlaps no obstacle and the grid
    reaches it from the start. The IK keeps the base out of the static obstacles all the
    way (:func:`smmp.ik.solve_ik`), so a seed in a region the start does not reach can only
    end there, where no goal is accepted (:func:`smmp.refine.candidate_goals`): on the
    door, such seeds (behind the end wall) gave 2 goals in 44 tries."""
    footprint, grid = mp.scene.footprint, mp.scene.grid
    if grid is None:
        return footprint.free_poses
    start = mp.q_start[mp.akr.base_dofs[:2]]

    def test(xy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        free = footprint.free_poses(xy, yaw)
        free[free] = grid.reachable_many(start, xy[free])
        return free

    return test


def action_request(problem, actions: Sequence[Action], i: int, world: WorldState, seed: int,
                   settings: PlanningSettings, deadline: Deadline, depth: int = 0, draw: int = 0,
                   known: tuple[np.ndarray, ...] = ()):
    """The action problem of action ``i`` in ``world`` and the refiner's request for it.

    ``request.next_request(q)`` builds (lazily) the request of action ``i + 1`` in the world
    that ending action ``i`` at ``q`` leads to; look-ahead requests draw their own seeded
    random numbers, so looking ahead never changes what the current action samples.
    ``draw`` > 0 asks for a fresh, differently seeded sample of the same action (for a
    backtrack that finds every goal of the earlier samples spent). ``known``: the goals of
    the action the previous action's look-ahead sampled (its ``GoalSelection.next_goals``),
    hints for the request; ``request.carried()`` gives the configuration carried along with
    a held object (``ActionProblem.carried_configuration``), computed only when asked.
    """
    ap = build_action_problem(problem, world, actions[i], settings)
    mp = ap.problem
    ref = mp.q_start if ap.reference is None else ap.reference
    seeder = base_seeder(mp.akr, ref, ap.target_xy, ap.seed_reach, ap.fixed, free_pose=_seed_pose_test(mp),
                         near=ap.carried_base)

    def next_request(q: np.ndarray):
        if i + 1 >= len(actions):
            return None
        after = apply_action(problem, world, ap, q)
        return action_request(problem, actions, i + 1, after, seed, settings, deadline, depth + 1, draw)[1]

    rng = np.random.default_rng([seed, i, depth] + ([draw] if draw else []))
    return ap, GoalRequest(mp, seeder, rng, ap.weights, deadline, next_request, ap.reference, tuple(known),
                           ap.carried_configuration)


BUDGET_SPENT = "timeout: the plan's time budget is spent"  # a plan's failure reason, whichever way it ran out
FRESH_DRAWS = 5  # fresh samples one backtrack may draw (a refiner may keep finding goals like the failed ones)
ALIKE_BASE_M = 0.25  # goals whose bases are this close ...
ALIKE_YAW_RAD = 0.5  # ... and this alike in heading count as the same choice


def _alike(q: np.ndarray, ref: np.ndarray, akr) -> bool:
    b, yaw = akr.base_dofs, akr.base_dof("base_yaw")
    close = np.linalg.norm(q[b[:2]] - ref[b[:2]]) < ALIKE_BASE_M
    if yaw is not None:
        d = angles.turn(q[yaw] - ref[yaw])
        close = close and abs(d) < ALIKE_YAW_RAD
    return bool(close)


def component_error(exc: BaseException) -> tuple[str, str]:
    """The one-line text of a component's exception and its traceback (for the result
    file, never the terminal)."""
    return f"{type(exc).__name__}: {exc}", "".join(traceback.format_exception(exc))


class _Watched:
    """The stack's initialiser as a backend sees it: the same calls, and every documented
    fallback it reports is kept for the step record."""

    def __init__(self, initialiser):
        self._inner = initialiser
        self.fallbacks: list[str] = []

    def initial_trajectory(self, problem, query, waypoints):
        guess = self._inner.initial_trajectory(problem, query, waypoints)
        if getattr(guess, "fallback", ""):
            self.fallbacks.append(guess.fallback)
        return guess

    def __getattr__(self, name):
        return getattr(self._inner, name)


def _attempt(ap: ActionProblem, backend, initialiser, query: MotionQuery) -> tuple[StepRecord, MotionResult | None]:
    """Plan and validate one action towards ``query.q_goal``. A backend (or initialiser)
    that raises ends the attempt as :attr:`Failure.ERROR` (its traceback in the step's
    info); it never takes the plan down."""
    mp = ap.problem
    watched = _Watched(initialiser) if initialiser is not None else None
    t0 = time.perf_counter()
    try:
        result = backend.solve(mp, query, watched)
    except SmmpError:
        raise
    except Exception as exc:  # a broken component: recorded, not hidden
        t1 = time.perf_counter()
        text, tb = component_error(exc)
        return StepRecord(ap.action, False, Failure.ERROR, text, timings={"motion_s": t1 - t0, "validate_s": 0.0},
                          info={"traceback": tb}, fallbacks=tuple(watched.fallbacks if watched else ())), None
    t1 = time.perf_counter()
    check = validate(mp, result.trajectory)
    t2 = time.perf_counter()
    info = {"backend": {"success": result.success, "failure": result.failure.value if result.failure else None,
                        "reason": result.reason, "iterations": result.iterations, **result.info},
            "validation": check.checks}
    base = arm = 0.0
    if result.trajectory is not None:
        W = result.trajectory.waypoints
        base = base_effort(W, np.asarray(mp.akr.base_dofs[:2]))
        arm = arm_effort(W, np.asarray(mp.akr.arm_dofs))
    failure, reason = None, ""
    if not check.success:  # the backend's own failure explains the validator's verdict best
        failure = result.failure or check.failure
        reason = check.reason if result.success or not result.reason else f"{result.reason} ({check.reason})"
    step = StepRecord(ap.action, check.success, failure, reason, {"motion_s": t1 - t0, "validate_s": t2 - t1},
                      base, arm, result.trajectory, info, tuple(watched.fallbacks if watched else ()))
    return step, result


def _select_goals(refiner, request: GoalRequest) -> tuple[GoalSelection, tuple[str, str] | None]:
    """The refiner's selection; or an empty one and (error text, traceback) when it raised."""
    try:
        return refiner.select_goals(request), None
    except SmmpError:
        raise
    except Exception as exc:
        return GoalSelection(()), component_error(exc)


def plan_actions(problem, components: "Components", actions: Sequence[Action], world: WorldState, seed: int,
                 settings: PlanningSettings, progress: Callable[[str], None] | None = None) -> list[StepRecord]:
    """Plan the actions in order. When an action's motion fails, its next-ranked goals are
    tried (``settings.goal_tries`` per visit); when none works, the previous action is
    re-planned to its next goal unlike every goal of it that led to a failure here — sampled
    afresh when the ranked ones are spent; an action that cannot send the plan back (the
    first, or the previous has no goal left) goes on with its own next goals, sampled afresh
    likewise, unless its refiner raised or found none: that ends the plan. Each of these
    backtracks counts, at most ``settings.backtracks`` per plan (None: as many as the budget
    allows). Every attempt gets at most ``settings.time_budget`` seconds, and all attempts
    together at most that per action of the plan."""
    refiner, initialiser, backend = components.refiner, components.initialiser, components.motion_backend
    deadline = Deadline(settings.time_budget * max(1, len(actions)))
    worlds = [world]
    steps: list[StepRecord] = []
    pending: dict[int, list] = {}  # action index -> goals not tried yet
    refine_info: dict[int, dict] = {}
    spent: dict[int, dict] = {}  # action index -> accumulated timings of every attempt
    fell_back: dict[int, list[str]] = {}  # action index -> fallbacks reported in every attempt
    led_to_failure: dict[int, list[np.ndarray]] = {}  # action index -> its goals the next action failed from
    draws: dict[int, int] = {}  # action index -> fresh samples drawn for it by backtracking
    # action index -> its goals sampled by the previous action's look-ahead, for its first visit
    # (after a backtrack it samples afresh in the new world)
    ahead: dict[int, tuple] = {}
    backtracks = 0
    furthest: tuple[int, StepRecord] | None = None  # the last failure of the furthest action that failed
    say = progress or (lambda msg: None)
    n = len(actions)

    def may_backtrack() -> bool:
        return settings.backtracks is None or backtracks < settings.backtracks

    def counted() -> str:
        return f"{backtracks}" if settings.backtracks is None else f"{backtracks}/{settings.backtracks}"

    def untried(k: int, goals: list, akr) -> list:
        return [q for q in goals if not any(_alike(q, f, akr) for f in led_to_failure.get(k, ()))]

    def refill(k: int, akr) -> str:
        """Fresh goals of action ``k`` when its ranked ones are spent (while the budget lasts)."""
        said = ""
        for _ in range(FRESH_DRAWS):
            if pending[k] or deadline.expired():
                break
            draws[k] = draws.get(k, 0) + 1
            t0 = time.perf_counter()
            budget = Deadline(min(settings.time_budget, deadline.remaining()))
            _, request = action_request(problem, actions, k, worlds[k], seed, settings, budget, draw=draws[k])
            selection, _ = _select_goals(refiner, request)
            spent[k]["refine_s"] += time.perf_counter() - t0
            pending[k] = untried(k, list(selection.goals), akr)
            ahead[k + 1] = selection.next_goals
            said = f"sampled afresh (draw {draws[k]}), "
        return said
    i = 0
    while i < len(actions):
        say(f"[{i + 1}/{n}] {actions[i]} ...")
        t0 = time.perf_counter()
        ap, request = action_request(problem, actions, i, worlds[i], seed, settings, Deadline(settings.time_budget),
                                     known=ahead.pop(i, ()))
        t1 = time.perf_counter()
        refine_error, why_none = None, ""
        if i not in pending:
            selection, refine_error = _select_goals(refiner, request)
            pending[i], refine_info[i], why_none = list(selection.goals), dict(selection.info), selection.why_none
            ahead[i + 1] = selection.next_goals
        t2 = time.perf_counter()
        acc = spent.setdefault(i, {"build_s": 0.0, "refine_s": 0.0, "motion_s": 0.0, "validate_s": 0.0})
        acc["build_s"] += t1 - t0
        acc["refine_s"] += t2 - t1
        step, result, tried, had_goals = None, None, 0, bool(pending[i])
        while pending[i] and tried < settings.goal_tries and not deadline.expired():
            tried += 1
            budget = min(settings.time_budget, deadline.remaining())
            goal = pending[i].pop(0)
            query = MotionQuery(goal, budget, seed * 1000 + i, alternatives=tuple(pending[i]))
            step, result = _attempt(ap, backend, initialiser, query)
            fell_back.setdefault(i, []).extend(step.fallbacks)
            acc["motion_s"] += step.timings["motion_s"]
            acc["validate_s"] += step.timings["validate_s"]
            if step.success:
                break
        if step is None:
            error_info = {"traceback": refine_error[1]} if refine_error else {}
            if refine_error:
                failure, reason = Failure.ERROR, f"refiner failed: {refine_error[0]}"
            elif had_goals or deadline.expired():  # goals untried, or sampling cut short
                failure, reason = Failure.TIMEOUT, BUDGET_SPENT + (
                    "" if had_goals else f" choosing goals ({why_none or 'none found'})")
            elif acc["motion_s"] == 0:
                failure, reason = Failure.NO_GOAL, ("no IK goal: no valid goal configuration found"
                                                    + (f" ({why_none})" if why_none else ""))
            else:
                failure, reason = Failure.NO_GOAL, "no IK goal: every goal configuration was tried"
            step = StepRecord(actions[i], False, failure, reason, info=error_info)
        blocked = _blocked_by(furthest, i) if step.failure is Failure.TIMEOUT else ""
        step = replace(step, failure_reason=step.failure_reason + blocked, timings=dict(acc),
                       fallbacks=tuple(fell_back.get(i, ())),
                       info={**step.info, "refiner": refine_info.get(i, {}), "goals_tried": tried,
                             "backtracks": backtracks})
        del steps[i:]
        steps.append(step)
        say(_step_line(i, n, step, time.perf_counter() - t0, tried, deadline))
        if not step.success and step.failure is not Failure.TIMEOUT and (furthest is None or i >= furthest[0]):
            furthest = (i, step)
        if step.success:
            del worlds[i + 1:]
            worlds.append(apply_action(problem, worlds[i], ap, result.trajectory.waypoints[-1]))
            i += 1
            continue
        if i > 0 and may_backtrack() and not deadline.expired():
            # the previous action ends elsewhere; goals like those that led to a failure here
            # would lead to the same local minima (the paper's argument for down-sampling)
            led_to_failure.setdefault(i - 1, []).append(steps[i - 1].trajectory.waypoints[-1])
            pending[i - 1] = untried(i - 1, pending.get(i - 1, []), ap.problem.akr)
            fresh = refill(i - 1, ap.problem.akr)
            if pending[i - 1]:
                backtracks += 1
                say(f"  backtrack {counted()}: [{i}/{n}] {actions[i - 1]} re-planned to its "
                    f"next goal ({fresh}{len(pending[i - 1])} left)")
                pending.pop(i, None)  # this action is sampled afresh in the new world
                i -= 1
                continue
        if may_backtrack() and step.failure not in (Failure.ERROR, Failure.NO_GOAL) and not deadline.expired():
            fresh = refill(i, ap.problem.akr)  # no way back: this action's own next goals
            if pending[i]:
                backtracks += 1
                say(f"  backtrack {counted()}: [{i + 1}/{n}] {actions[i]} goes on to its "
                    f"next goals ({fresh}{len(pending[i])} left)")
                continue
        if deadline.expired() and may_backtrack() and (i > 0 or step.failure not in (Failure.ERROR, Failure.NO_GOAL)):
            # the plan would have gone on (back to the previous action, or to this one's
            # next goals) but the budget ran out, perhaps while sampling goals afresh for
            # it: the plan stops for want of time, whatever this visit ended in
            steps[-1] = replace(step, failure=Failure.TIMEOUT,
                                failure_reason=BUDGET_SPENT + _blocked_by(furthest, i))
        break
    return steps


def _blocked_by(furthest: "tuple[int, StepRecord] | None", i: int) -> str:
    """What the budget was spent on: the last failure of the furthest action that failed,
    when a plan that backtracked runs out of time (the kind stays a timeout)."""
    if furthest is None:
        return ""
    k, step = furthest
    where = "this action" if k == i else str(step.action)
    return f"; before, {where} last failed: {step.failure.value} ({step.failure_reason})"


def _step_line(i: int, n: int, step: StepRecord, visit_s: float, tried: int, deadline: Deadline) -> str:
    """How a visit of an action ended, for the progress display: its time, goals tried,
    the plan's budget used."""
    outcome = "ok" if step.success else f"FAILED ({step.failure.value if step.failure else '?'})"
    return (f"[{i + 1}/{n}] {step.action} {outcome} in {visit_s:.2f} s, "
            f"{tried} goal{'s' if tried != 1 else ''} tried; elapsed {deadline.elapsed():.1f} s of "
            f"{deadline.seconds:.0f} s")


@dataclass(frozen=True)
class Components:
    """The instantiated components of a stack that plan motions (the task planner runs before)."""

    refiner: Any
    initialiser: Any
    motion_backend: Any
