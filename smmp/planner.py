"""``smmp.Planner``: the one way in, in the spirit of OMPL's ``SimpleSetup``.

    planner = Planner("door_corridor", method="akr")
    result = planner.plan(seed=0)
    result.success, result.steps[1].trajectory

Everything underneath stays reachable: the stack and its components, the task plan
(:meth:`Planner.task_plan`), one action's immutable motion problem in a given world
(:meth:`Planner.action_problem`), the world after an action (:meth:`Planner.world_after`)
and the validator (:meth:`Planner.validate`). The CLI, the benchmark runner and the tests
all plan through this class.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from smmp import angles
from smmp.actions import ActionProblem, PlanningSettings, apply_action, build_action_problem
from smmp.binding import Action, bind_plan
from smmp.errors import SmmpError
from smmp.locate import find_problem, scene_hash
from smmp.motion import Failure, Trajectory
from smmp.orchestrator import Components, PlanResult, plan_actions, sample_start
from smmp.problem import Problem, load_problem
from smmp.stack import Stack, load_stack_file, method_stack
from smmp.validate import Validation, validate
from smmp.world import WorldState, initial_world

DEFAULT_METHOD = "akr"


@dataclass(frozen=True)
class TaskPlan:
    """The actions to plan and how they were obtained (``record``, written to the result).
    ``failure`` is set when the task planner found no plan (``actions`` is then empty)."""

    actions: tuple[Action, ...]
    record: Mapping[str, Any] = field(default_factory=dict)
    failure: str = ""

    @property
    def solved(self) -> bool:
        return not self.failure

    @property
    def time_s(self) -> float:
        return float(self.record.get("time_s", 0.0))


class Planner:
    """Plans one problem with one stack.

    ``problem``: a :class:`~smmp.problem.Problem`, a folder (or its scene.toml), or a name on
    the problem search path (:mod:`smmp.locate`). ``method`` names a registered method
    (default ``akr``); ``stack`` is a :class:`~smmp.stack.Stack` or a stack file (TOML) and
    excludes ``method``. ``settings`` apply to every action (time budget, goal tries, ...).
    """

    def __init__(self, problem: Problem | str | Path, method: str | None = None, stack: Stack | str | Path | None = None,
                 settings: PlanningSettings | None = None, registry=None):
        from smmp.registry import default_registry

        if method is not None and stack is not None:
            raise SmmpError("Planner: give a method or a stack, not both")
        self.registry = registry or default_registry()
        self.problem = problem if isinstance(problem, Problem) else load_problem(find_problem(problem))
        if isinstance(stack, Stack):
            self.stack = stack
        elif stack is not None:
            self.stack = load_stack_file(stack, self.registry)
        else:
            self.stack = method_stack(self.registry, method or DEFAULT_METHOD)
        self.settings = settings or PlanningSettings()
        self._task_plan: TaskPlan | None = None

    # -- what the plan is made of ------------------------------------------------------
    @cached_property
    def problem_hash(self) -> str:
        """Content hash of the problem folder (recorded in every result)."""
        return scene_hash(self.problem.folder)

    def component(self, kind: str):
        """A fresh instance of the stack's component of ``kind``."""
        return self.stack.create(self.registry, kind)

    def task_plan(self) -> TaskPlan:
        """The folder's pinned actions, else the stack's task planner on its problem.pddl
        with the bundled AKR domain, bound to the scene (computed once per planner; the
        search itself once per content in the process, or across processes with
        ``$SMMP_TASK_PLAN_CACHE``: ``smmp.taskplan.solve_cached``)."""
        if self._task_plan is None:
            self._task_plan = self._make_task_plan()
        return self._task_plan

    def _make_task_plan(self) -> TaskPlan:
        problem = self.problem
        if problem.actions:
            return TaskPlan(tuple(problem.actions), {"source": "pinned", "time_s": 0.0})
        if problem.pddl is None:
            raise SmmpError(f"{problem.scene_file}: pddl: this problem has no PDDL problem file and no pinned actions")
        from smmp.taskplan import domain_path, solve_cached

        choice = self.stack.choices["task_planner"]
        t0 = time.perf_counter()
        result, cached = solve_cached(self.component("task_planner"), choice.params, domain_path("akr"), problem.pddl)
        elapsed = time.perf_counter() - t0
        record = {"source": "task_planner", "planner": choice.name, "time_s": elapsed, "cached": cached,  # "", "memory", "disk"
                  "status": result.status, "plan": result.plan_lines(), "search_time_s": result.search_time,
                  "expanded": result.expanded, "generated": result.generated}
        if not result.solved:
            return TaskPlan((), record, f"{problem.pddl}: task planning {result.status}: {result.message or 'no plan'}")
        return TaskPlan(bind_plan(result.actions, problem.scene.objects, where=str(problem.pddl)), record)

    def sample_start(self, seed: int = 0) -> tuple[float, float, float]:
        """The seeded start base pose of trial ``seed`` (the same for every stack)."""
        return sample_start(self.problem, np.random.default_rng(seed))

    def check_start(self, start, where: str = "start") -> tuple[float, float, float]:
        """``start`` as (x, y, yaw), the yaw wrapped into (−π, π], if it is three finite
        numbers, inside the arena, with the robot (arm at home) touching nothing; else one
        :class:`SmmpError` line saying why (naming what the robot would collide with)."""
        try:
            pose = tuple(float(v) for v in start)
        except (TypeError, ValueError):
            pose = ()
        if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
            raise SmmpError(f"{where}: expected three finite numbers X,Y,YAW, got {start!r}")
        arena = self.problem.scene.arena
        if not arena.contains(pose[0], pose[1]):
            raise SmmpError(f"{where}: ({pose[0]:g}, {pose[1]:g}) is outside the arena of {self.problem.scene_file} "
                            f"(x in [{arena.x[0]:g}, {arena.x[1]:g}], y in [{arena.y[0]:g}, {arena.y[1]:g}])")
        from smmp.kinematics.akr import build_robot_akr
        from smmp.world import static_geometry

        world = initial_world(self.problem, pose)
        akr = build_robot_akr(self.problem.robot, static=static_geometry(self.problem, world))
        pairs = akr.compiled.colliding_pairs(akr.named_q(world.robot), 0.0)
        if pairs:
            a, b = pairs[0]
            more = f" (and {len(pairs) - 1} more pair(s))" if len(pairs) > 1 else ""
            raise SmmpError(f"{where}: the robot at ({pose[0]:g}, {pose[1]:g}, {pose[2]:g}) collides: {a} "
                            f"with {b}{more}")
        return pose[0], pose[1], angles.wrap(pose[2])

    def initial_world(self, start: tuple[float, float, float] | None = None, seed: int = 0) -> WorldState:
        """The world before the first action, the robot at ``start`` (default: sampled)."""
        return initial_world(self.problem, start if start is not None else self.sample_start(seed))

    def action_problem(self, index: int = 0, world: WorldState | None = None,
                       start: tuple[float, float, float] | None = None, seed: int = 0) -> ActionProblem:
        """The motion problem of action ``index`` of the task plan in ``world`` (default: the
        initial world with the robot at ``start``, or at the start sampled for ``seed``)."""
        task = self.task_plan()
        if not task.solved:
            raise SmmpError(task.failure)
        actions = task.actions
        if not 0 <= index < len(actions):
            raise SmmpError(f"action index {index}: the plan has {len(actions)} actions")
        return build_action_problem(self.problem, world or self.initial_world(start, seed), actions[index],
                                    self.settings)

    def world_after(self, ap: ActionProblem, world: WorldState, q_final: np.ndarray) -> WorldState:
        """The world once ``ap``'s action has ended at ``q_final``."""
        return apply_action(self.problem, world, ap, q_final)

    @staticmethod
    def validate(ap: ActionProblem, trajectory: Trajectory | None) -> Validation:
        """The strict, backend-independent verdict on a trajectory of ``ap``."""
        return validate(ap.problem, trajectory)

    # -- planning ----------------------------------------------------------------------
    def plan(self, seed: int = 0, start: tuple[float, float, float] | None = None,
             progress: Callable[[str], None] | None = None) -> PlanResult:
        """Plan every action; ``start`` (x, y, yaw) defaults to the start sampled for ``seed``.
        A task plan that cannot be had ends the result as :attr:`Failure.TASK_PLAN`."""
        t0 = time.perf_counter()
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise SmmpError(f"seed: expected a non-negative integer, got {seed!r}")
        start = self.check_start(start) if start is not None else self.sample_start(seed)
        base = PlanResult(self.problem.name, str(self.problem.folder.resolve()), self.problem_hash,
                          self.stack.name, seed, start, False, stack=self.stack.to_dict())
        task = self.task_plan()
        if not task.solved:
            return replace(base, failure=Failure.TASK_PLAN, failure_reason=task.failure, task_plan=dict(task.record),
                           planning_time_s=time.perf_counter() - t0 + task.time_s)
        t1 = time.perf_counter()
        components = Components(self.component("refiner"), self.component("initialiser"),
                                self.component("motion_backend"))
        steps = plan_actions(self.problem, components, task.actions, initial_world(self.problem, start), seed,
                             self.settings, progress)
        failed = [s for s in steps if not s.success]
        success = len(steps) == len(task.actions) and not failed
        return replace(
            base, success=success, failure=failed[0].failure if failed else None,
            failure_reason=f"{failed[0].action}: {failed[0].failure_reason}" if failed else "",
            planning_time_s=time.perf_counter() - t1 + task.time_s,
            base_effort_m=float(sum(s.base_effort_m for s in steps)),
            arm_effort_rad=float(sum(s.arm_effort_rad for s in steps)),
            actions=task.actions, task_plan=dict(task.record), steps=tuple(steps))
