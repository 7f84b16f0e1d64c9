"""Actions: the one type of a symbolic action from the task plan to the result.

A task plan in the AKR domain (``domains/akr.pddl``) names objects, grasps and goal states;
a problem folder's scene defines objects with named ``grasps`` and named ``goals``. Binding
turns a ground PDDL action such as ``pick-akr(robot, door, handle, closed)`` into the
:class:`Action` "attach to object ``door`` at grasp ``handle``", and
``place-akr(robot, door, opened)`` into "drive ``door`` to goal ``opened``". A scene's
pinned ``actions`` (``"pick-akr door handle"``) are bound by the same function, so every
action is checked once, here, against the scene.

Accepted argument layouts:

* the AKR domain's: ``pick-akr ?akr ?object ?grasp ?state``, ``place-akr ?akr ?object ?state``;
* the short form of a scene's pinned ``actions``: ``pick-akr object grasp``, ``place-akr object goal``.

``goto-akr`` (the domain's base move) is not executed by the motion layer: in the AKR, the
approach is part of ``pick-akr``'s motion. A plan that needs it is rejected with a clear error.

PDDL is case-insensitive and Unified Planning lower-cases every name, so names are matched
exactly first and then case-insensitively (when that is unambiguous).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

from smmp.errors import SmmpError
from smmp.taskplan import GroundAction

#: The verbs the motion layer executes.
VERBS: tuple[str, ...] = ("pick-akr", "place-akr")

#: action name -> argument roles in domains/akr.pddl
AKR_SIGNATURES: dict[str, tuple[str, ...]] = {
    "pick-akr": ("akr", "object", "grasp", "state"),
    "place-akr": ("akr", "object", "goal"),
}
SHORT_SIGNATURES: dict[str, tuple[str, ...]] = {
    "pick-akr": ("object", "grasp"),
    "place-akr": ("object", "goal"),
}



@dataclass(frozen=True)
class Action:
    """One executable action: ``pick-akr`` an ``object`` at grasp ``param``, or ``place-akr``
    it to its goal ``param``. ``source`` is the ground action it was bound from."""

    verb: str
    object: str
    param: str
    source: GroundAction = field(default=("", ()), compare=False)

    def __post_init__(self) -> None:
        if self.verb not in VERBS:
            raise ValueError(f"action verb must be one of {VERBS}, got {self.verb!r}")

    @property
    def is_pick(self) -> bool:
        return self.verb == "pick-akr"

    def __str__(self) -> str:
        return f"{self.verb}({self.object}, {self.param})"


def _lookup(table: Mapping[str, Any], name: str, what: str, where: str, action: str) -> str:
    if name in table:
        return name
    folded = [k for k in table if k.lower() == name.lower()]
    if len(folded) == 1:
        return folded[0]
    known = ", ".join(sorted(table)) or "none"
    raise SmmpError(f"{where}: action {action}: no {what} {name!r} (known: {known})")


def bind_action(action: GroundAction, objects: Mapping[str, Any], where: str = "plan") -> Action:
    """Bind one ground action ``(name, args)`` to an :class:`Action` of the scene.

    ``objects`` maps scene object names to objects with ``grasps`` and ``goals`` dicts
    (:class:`smmp.problem.SceneObject`).
    """
    name, args = action[0], tuple(action[1])
    verb = name.lower()
    text = f"{name}({', '.join(args)})"
    if verb == "goto-akr":
        raise SmmpError(f"{where}: action {text}: the motion layer executes {' and '.join(VERBS)} only "
                        "(an AKR's approach is part of pick-akr); pin the actions in scene.toml instead")
    if verb not in AKR_SIGNATURES:
        raise SmmpError(f"{where}: action {text}: not an AKR action (expected one of: {', '.join(VERBS)})")
    roles = None
    for table in (AKR_SIGNATURES, SHORT_SIGNATURES):
        if len(table[verb]) == len(args):
            roles = dict(zip(table[verb], args))
    if roles is None:
        layouts = " or ".join(" ".join(t[verb]) for t in (AKR_SIGNATURES, SHORT_SIGNATURES))
        raise SmmpError(f"{where}: action {text}: expected arguments {layouts}")
    obj_name = _lookup(objects, roles["object"], "scene object", where, text)
    obj = objects[obj_name]
    if verb == "pick-akr":
        param = _lookup(getattr(obj, "grasps", {}) or {}, roles["grasp"], f"grasp of {obj_name!r}", where, text)
    else:
        param = _lookup(getattr(obj, "goals", {}) or {}, roles["goal"], f"goal of {obj_name!r}", where, text)
    return Action(verb, obj_name, param, source=(name, args))


def bind_plan(actions: Iterable[GroundAction], objects: Mapping[str, Any], where: str = "plan") -> tuple[Action, ...]:
    """Bind every action of a plan (see :func:`bind_action`)."""
    return tuple(bind_action(a, objects, f"{where}: step {i}") for i, a in enumerate(actions, 1))


def parse_pinned(text: str) -> GroundAction:
    """A pinned action as scene.toml spells it (``"pick-akr door handle"``) as a ground action."""
    words = text.split()
    return (words[0], tuple(words[1:])) if words else ("", ())

