"""Planning stacks: which component of each kind, with which parameters.

A stack comes from a method (``--method akr``) or a TOML stack file (``--stack f.toml``)::

    method = "akr"              # optional: start from a method's choices

    [motion_backend]
    name = "trajopt"            # optional when a method supplies it
    waypoints = 40              # any other key is a declared parameter

Every name and parameter is checked against the registry; errors name file and key.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

from smmp.components import KINDS, Choice
from smmp.errors import SmmpError
from smmp.limits import toml_loads
from smmp.registry import Registry


@dataclass(frozen=True)
class Stack:
    """A fully resolved stack: every kind has a component name and complete, checked params.
    ``warnings``: one line per component the stack selects that another one never uses."""

    name: str
    choices: Mapping[str, Choice]
    warnings: tuple[str, ...] = field(default=(), compare=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            **{k: {"name": c.name, **dict(c.params)} for k, c in self.choices.items()},
        }

    def create(self, registry: Registry, kind: str):
        return registry.create(kind, self.choices[kind], f"{self.name}: [{kind}]")


def resolve(registry: Registry, name: str, choices: Mapping[str, Choice], where: str) -> Stack:
    """Check each choice against the registry and fill in defaults."""
    resolved = {}
    for kind in KINDS:
        if kind not in choices:
            raise SmmpError(f"{where}: no {kind} selected (give [{kind}] name = ... or a method)")
        ch = choices[kind]
        comp = registry.component(kind, ch.name, f"{where}: [{kind}].name")
        resolved[kind] = Choice(ch.name, comp.resolve(ch.params, f"{where}: [{kind}]"))
    return Stack(name, resolved)


def unused_warnings(registry: Registry, stack: Stack, data: Mapping[str, Any], where: str) -> tuple[str, ...]:
    """A line for each component of ``stack`` that another of its components declares it
    never uses (:attr:`Component.unused`), when the stack file ``data`` mentions the unused
    kind or names the component that ignores it (a method's own placeholder choices, such
    as ``rrtc``'s initialiser, are not warned)."""
    out = []
    for kind, choice in stack.choices.items():
        comp = registry.component(kind, choice.name)
        for other in comp.unused:
            if other in data or "name" in (data.get(kind) or {}):
                out.append(f"{where}: warning: [{other}] {stack.choices[other].name!r} is ignored: "
                           f"{kind} {comp.name!r} does not use the stack's {other}")
    return tuple(out)


def method_stack(registry: Registry, method_name: str) -> Stack:
    method = registry.method(method_name, "--method")
    return resolve(registry, method.name, method.choices, f"method {method.name!r}")


def read_stack_toml(path: str | Path) -> dict[str, Any]:
    """The raw table of a stack file (checked later by :func:`stack_from_dict`)."""
    path = Path(path)
    try:
        return toml_loads(path.read_text(encoding="utf-8"), str(path))
    except FileNotFoundError:
        raise SmmpError(f"{path}: stack file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise SmmpError(f"{path}: invalid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SmmpError(f"{path}: cannot read stack file: {exc}") from None


def load_stack_file(path: str | Path, registry: Registry) -> Stack:
    return stack_from_dict(read_stack_toml(path), registry, str(path))


def stack_from_dict(data: Mapping[str, Any], registry: Registry, where: str) -> Stack:
    allowed = ("method", *KINDS)
    for key in data:
        if key not in allowed:
            raise SmmpError(f"{where}: unknown key {key!r}; allowed: {', '.join(allowed)}")
    choices: dict[str, Choice] = {}
    name = Path(where).stem
    if "method" in data:
        if not isinstance(data["method"], str):
            raise SmmpError(f"{where}: method: expected a method name (str), got {data['method']!r}")
        method = registry.method(data["method"], f"{where}: method")
        choices.update(method.choices)
        name = f"{method.name}+{name}"
    for kind in KINDS:
        if kind not in data:
            continue
        table = data[kind]
        if not isinstance(table, dict):
            raise SmmpError(f"{where}: {kind}: expected a table [{kind}], got {table!r}")
        table = dict(table)
        base = choices.get(kind)
        if "name" in table:
            comp_name = table.pop("name")
            if not isinstance(comp_name, str):
                raise SmmpError(f"{where}: [{kind}].name: expected a component name (str), got {comp_name!r}")
            params = dict(base.params) if base and base.name == comp_name else {}
        elif base is not None:
            comp_name, params = base.name, dict(base.params)
        else:
            raise SmmpError(f"{where}: [{kind}].name missing and no method to take it from")
        params.update(table)
        choices[kind] = Choice(comp_name, params)
    stack = resolve(registry, name, choices, where)
    return replace(stack, warnings=unused_warnings(registry, stack, data, where))
