"""Components and methods as plain data.

A *component* is one interchangeable piece of the planning stack (a task planner, a motion
backend, an initialiser or a refiner). Plugins describe each with a :class:`Component`:
its kind, its name, the parameters it accepts (type and default) and a factory. The core
validates parameters against these declarations before calling the factory, so every
component gets checked, typed values and a stack file can be rejected with a precise line.
A declaration may also bound its values (``min``/``max``, each inclusive unless
``min_open``/``max_open``), require lists of given lengths (``lengths``) and allow
non-finite floats (``finite=False``; by default NaN and infinities are refused).

A *method* is a named stack: one choice (name + parameters) per kind, e.g. ``akr``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from smmp.errors import SmmpError

#: Every component kind, in the order a planning stack uses them.
KINDS: tuple[str, ...] = ("task_planner", "refiner", "initialiser", "motion_backend")

#: Types a parameter may declare. Lists hold floats (weights, vectors) or strings.
PARAM_TYPES = ("bool", "int", "float", "str", "list[float]", "list[str]")


@dataclass(frozen=True)
class Param:
    """One declared parameter of a component: its type, default and allowed values.

    ``min``/``max`` bound ints, floats and every item of a ``list[float]`` (inclusive;
    ``min_open``/``max_open`` exclude the bound); ``lengths`` lists the allowed lengths of
    a list; ``choices`` the allowed values of a ``str`` (or of every item of a
    ``list[str]``); floats must be finite unless ``finite`` is False. ``validate``, for
    values a list cannot name (``qpsolvers:NAME``), returns why a value is refused (one
    line) or ``""``.
    """

    name: str
    type: str
    default: Any
    help: str = ""
    choices: tuple | None = None
    min: float | None = None
    max: float | None = None
    min_open: bool = False
    max_open: bool = False
    lengths: tuple[int, ...] | None = None
    finite: bool = True
    validate: Callable[[Any], str] | None = None

    def __post_init__(self) -> None:
        if self.type not in PARAM_TYPES:
            raise ValueError(f"parameter {self.name!r}: type must be one of {PARAM_TYPES}")
        if (self.min is not None or self.max is not None) and self.type not in ("int", "float", "list[float]"):
            raise ValueError(f"parameter {self.name!r}: bounds need a numeric type, not {self.type}")
        if self.lengths is not None and not self.type.startswith("list["):
            raise ValueError(f"parameter {self.name!r}: lengths need a list type, not {self.type}")
        if self.default is not None:
            object.__setattr__(self, "default", self.check(self.default, f"default of {self.name}"))

    def range_text(self) -> str:
        """The allowed values in words, e.g. ``an int in [3, 2000]``, ``a finite float > 0``."""
        what = {"int": "an int", "float": "a finite float" if self.finite else "a float", "bool": "a bool",
                "str": "a str", "list[float]": "a list of finite floats" if self.finite else "a list of floats",
                "list[str]": "a list of str"}[self.type]
        if self.lengths is not None:
            what += " of length " + " or ".join(map(str, self.lengths))
        if self.min is not None and self.max is not None:
            what += (f" {'with items ' if self.type.startswith('list') else ''}in "
                     f"{'(' if self.min_open else '['}{_num(self.min)}, {_num(self.max)}{')' if self.max_open else ']'}")
        elif self.min is not None:
            what += f"{' with items' if self.type.startswith('list') else ''} {'>' if self.min_open else '>='} {_num(self.min)}"
        elif self.max is not None:
            what += f"{' with items' if self.type.startswith('list') else ''} {'<' if self.max_open else '<='} {_num(self.max)}"
        if self.choices is not None:
            what += ", one of: " + ", ".join(map(str, self.choices))
        return what

    def check(self, value: Any, where: str) -> Any:
        """Return ``value`` coerced to this parameter's type, or raise :class:`SmmpError`
        (one line: ``where``, the value and the allowed range)."""
        ok, out = _coerce(self.type, value)
        if not ok:
            raise SmmpError(f"{where}: expected {self.type}, got {type(value).__name__} {_short(value)}")
        items = out if isinstance(out, tuple) else (out,)
        if self.lengths is not None and len(out) not in self.lengths:
            raise SmmpError(f"{where}: {len(out)} values given; allowed: {self.range_text()}")
        for v in items:
            if self.choices is not None and v not in self.choices:
                allowed = ", ".join(map(str, self.choices))
                raise SmmpError(f"{where}: {v!r} is not one of: {allowed}")
            if self.validate is not None:
                why = self.validate(v)
                if why:
                    raise SmmpError(f"{where}: {why}")
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                continue
            if self.finite and not math.isfinite(v):
                raise SmmpError(f"{where}: {v!r} is not a finite number; allowed: {self.range_text()}")
            low = self.min is not None and (v <= self.min if self.min_open else v < self.min)
            high = self.max is not None and (v >= self.max if self.max_open else v > self.max)
            if low or high or v != v:
                raise SmmpError(f"{where}: {v!r} is out of range; allowed: {self.range_text()}")
        return out


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else f"{x:g}"


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _coerce(kind: str, value: Any) -> tuple[bool, Any]:
    if kind == "bool":
        return isinstance(value, bool), value
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool), value
    if kind == "float":
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return True, float(value)
        return False, value
    if kind == "str":
        return isinstance(value, str), value
    if kind in ("list[float]", "list[str]"):
        if not isinstance(value, (list, tuple)):
            return False, value
        item = kind[5:-1]
        out = []
        for v in value:
            ok, c = _coerce(item, v)
            if not ok:
                return False, value
            out.append(c)
        return True, tuple(out)
    return False, value


@dataclass(frozen=True)
class Component:
    """A plugin-provided component: declared parameters plus a factory taking them as kwargs."""

    kind: str
    name: str
    factory: Callable[..., Any]
    params: tuple[Param, ...] = ()
    summary: str = ""
    plugin: str = ""  # filled in by the registry: which plugin provided it
    #: Why the component cannot be created here and how to fix it (e.g. the install command);
    #: "" when it is available. An unavailable component is listed but :meth:`create` refuses.
    unavailable: str = ""
    #: Other kinds of a stack this component never calls (a motion backend that plans without
    #: an initial trajectory: ``("initialiser",)``); a stack file selecting one is warned.
    unused: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"component {self.name!r}: kind must be one of {KINDS}")
        if not set(self.unused) <= set(KINDS) - {self.kind}:
            raise ValueError(f"component {self.name!r}: unused must name other kinds of {KINDS}")

    @property
    def available(self) -> bool:
        return not self.unavailable

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def resolve(self, given: Mapping[str, Any], where: str) -> dict[str, Any]:
        """Defaults overlaid with ``given``, each value checked; unknown keys rejected."""
        declared = {p.name: p for p in self.params}
        out = self.defaults()
        for key, value in given.items():
            if key not in declared:
                allowed = ", ".join(declared) or "(none)"
                raise SmmpError(
                    f"{where}.{key}: unknown parameter of {self.kind} {self.name!r}; allowed: {allowed}"
                )
            out[key] = declared[key].check(value, f"{where}.{key}")
        return out

    def create(self, params: Mapping[str, Any] | None = None, where: str = "parameters") -> Any:
        resolved = self.resolve(params or {}, where)
        if self.unavailable:
            raise SmmpError(f"{where}: {self.kind} {self.name!r} is not available: {self.unavailable}")
        return self.factory(**resolved)


@dataclass(frozen=True)
class Choice:
    """A component selected by name with parameter overrides (not yet validated)."""

    name: str
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Method:
    """A named planning stack, e.g. ``akr`` = fast-downward + window refiner + astar + trajopt."""

    name: str
    choices: Mapping[str, Choice]
    summary: str = ""
    plugin: str = ""

    def __post_init__(self) -> None:
        unknown = set(self.choices) - set(KINDS)
        if unknown:
            raise ValueError(f"method {self.name!r}: unknown kinds {sorted(unknown)}")


def with_plugin(item, plugin: str):
    return dataclasses.replace(item, plugin=plugin)
