"""Binding symbolic actions to motion requests.

A task plan in the AKR domain (``domains/akr.pddl``) names objects, grasps and goal states;
a problem folder's scene defines objects with named ``grasps`` and named ``goals``. Binding
turns ``pick-akr(robot, door, handle, closed)`` into "attach to object ``door`` at grasp
``handle``" and ``place-akr(robot, door, opened)`` into "drive ``door`` to goal ``opened``",
with the scene's :class:`~smmp.problem.Grasp` / :class:`~smmp.problem.Goal` attached.

Accepted argument layouts:

* the AKR domain's: ``pick-akr ?akr ?object ?grasp ?state``, ``place-akr ?akr ?object ?state``,
  ``goto-akr ?akr ?from ?to``;
* the short form of a scene's pinned ``actions``: ``pick-akr object grasp``, ``place-akr object goal``.

PDDL is case-insensitive and Unified Planning lower-cases every name, so names are matched
exactly first and then case-insensitively (when that is unambiguous).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

from smmp.errors import SmmpError

#: action name -> argument roles in domains/akr.pddl
AKR_SIGNATURES: dict[str, tuple[str, ...]] = {
    "pick-akr": ("akr", "object", "grasp", "state"),
    "place-akr": ("akr", "object", "goal"),
    "goto-akr": ("akr", "from", "to"),
}
SHORT_SIGNATURES: dict[str, tuple[str, ...]] = {
    "pick-akr": ("object", "grasp"),
    "place-akr": ("object", "goal"),
}


@dataclass(frozen=True)
class MotionRequest:
    """What the motion layer must do for one symbolic action (plain data).

    ``pick-akr``: ``object`` + ``grasp`` (name) and ``grasp_spec`` (the scene's grasp);
    ``place-akr``: ``object`` + ``goal`` (name) and ``goal_spec`` (the scene's goal);
    ``goto-akr``: ``pose`` (the target configuration's name; no object).
    """

    verb: str
    object: str | None = None
    grasp: str | None = None
    goal: str | None = None
    pose: str | None = None
    grasp_spec: Any = None
    goal_spec: Any = None
    source: tuple[str, tuple[str, ...]] = ("", ())

    @property
    def param(self) -> str | None:
        """The grasp (pick) or goal (place) name: the second argument of the short form."""
        return self.grasp if self.verb == "pick-akr" else self.goal if self.verb == "place-akr" else self.pose

    def short(self) -> tuple[str, tuple[str, ...]]:
        """``(verb, (object, grasp|goal))`` as a scene's pinned ``actions`` spell it."""
        if self.verb == "goto-akr":
            return (self.verb, (self.pose,))
        return (self.verb, (self.object, self.param))

    def __str__(self) -> str:
        return f"{self.verb}({', '.join(a for a in self.short()[1] if a)})"


def _lookup(table: Mapping[str, Any], name: str, what: str, where: str, action: str):
    if name in table:
        return name, table[name]
    folded = [k for k in table if k.lower() == name.lower()]
    if len(folded) == 1:
        return folded[0], table[folded[0]]
    known = ", ".join(sorted(table)) or "none"
    raise SmmpError(f"{where}: action {action}: no {what} {name!r} (known: {known})")


def _describe(name: str, args: Sequence[str]) -> str:
    return f"{name}({', '.join(args)})"


def bind_action(action, objects: Mapping[str, Any], where: str = "plan") -> MotionRequest:
    """Bind one symbolic action to a :class:`MotionRequest`.

    ``action`` is ``(name, args)`` (as in :class:`smmp.taskplan.TaskPlanResult.actions`) or an
    object with ``name`` and ``args`` (:class:`smmp.problem.Action`). ``objects`` maps scene
    object names to objects with ``grasps`` and ``goals`` dicts (:class:`smmp.problem.SceneObject`).
    """
    name, args = (action.name, tuple(action.args)) if hasattr(action, "args") else (action[0], tuple(action[1]))
    verb = name.lower()
    text = _describe(name, args)
    if verb not in AKR_SIGNATURES:
        raise SmmpError(f"{where}: action {text}: not an AKR action (expected one of: {', '.join(AKR_SIGNATURES)})")
    roles = None
    for table in (AKR_SIGNATURES, SHORT_SIGNATURES):
        if verb in table and len(table[verb]) == len(args):
            roles = dict(zip(table[verb], args))
    if roles is None:
        layouts = " or ".join(" ".join(t[verb]) for t in (AKR_SIGNATURES, SHORT_SIGNATURES) if verb in t)
        raise SmmpError(f"{where}: action {text}: expected arguments {layouts}")
    source = (name, args)
    if verb == "goto-akr":
        return MotionRequest(verb, pose=roles["to"], source=source)
    obj_name, obj = _lookup(objects, roles["object"], "scene object", where, text)
    if verb == "pick-akr":
        grasp, spec = _lookup(getattr(obj, "grasps", {}) or {}, roles["grasp"], f"grasp of {obj_name!r}", where, text)
        return MotionRequest(verb, object=obj_name, grasp=grasp, grasp_spec=spec, source=source)
    goal, spec = _lookup(getattr(obj, "goals", {}) or {}, roles["goal"], f"goal of {obj_name!r}", where, text)
    return MotionRequest(verb, object=obj_name, goal=goal, goal_spec=spec, source=source)


def bind_plan(actions: Iterable, objects: Mapping[str, Any], where: str = "plan") -> list[MotionRequest]:
    """Bind every action of a plan (see :func:`bind_action`)."""
    return [bind_action(a, objects, f"{where}: step {i}") for i, a in enumerate(actions, 1)]


def plan_problem(problem, planner=None, timeout: float | None = None, domain=None):
    """Task-plan a loaded problem folder (:func:`smmp.problem.load_problem`) and bind the plan.

    Uses ``problem.pddl`` with the bundled AKR domain (or ``domain``) and ``planner`` (a task
    planner component; default: ``fast-downward``). Returns ``(TaskPlanResult, [MotionRequest])``;
    the list is empty unless the task was solved.
    """
    from smmp.taskplan import create_task_planner, domain_path

    if getattr(problem, "pddl", None) is None:
        raise SmmpError(f"{problem.scene_file}: pddl: this problem has no PDDL problem file (problem.pddl)")
    planner = planner or create_task_planner()
    result = planner.solve(domain or domain_path("akr"), problem.pddl, timeout=timeout)
    if not result.solved:
        return result, []
    return result, bind_plan(result.actions, problem.scene.objects, where=str(problem.pddl))
