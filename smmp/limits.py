"""Limits on what an input may ask for, and the checks that apply them where inputs enter.

The numbers are documented with their arithmetic in ``docs/limits.md``: sizes that drive
memory (trajectory waypoints, occupancy grid cells, samples) are capped so that one plan
stays within about 2 GiB; nesting depths are capped well below where Python's parsers
recurse out of stack. Every check raises :class:`SmmpError` with one line naming the
file and field.
"""

from __future__ import annotations

import re
import tomllib
from typing import Any

from smmp.errors import SmmpError

#: Largest arena side (m); an arena is a floor area a mobile manipulator drives over.
MAX_ARENA_SIDE_M = 1000.0
#: Largest number of occupancy-grid cells of an arena (docs/limits.md: about 122 bytes per
#: cell measured while the grid is built, so 4 million cells stay under 0.5 GiB).
MAX_GRID_CELLS = 4_000_000
#: Largest |coordinate| (m) of an object or obstacle pose, and the largest shape size (m).
MAX_COORDINATE_M = 2000.0
#: Waypoints of one trajectory (docs/limits.md: about 71 KB per trajectory-optimisation
#: waypoint measured, SQP matrices and factorisation included, so 10 000 waypoints stay
#: under 1 GiB).
MAX_WAYPOINTS = 10_000
#: Collision samples inside each segment (each multiplies the collision rows of every segment).
MAX_SEGMENT_SAMPLES = 16
#: Collision rows per waypoint (K) and per segment sample.
MAX_COLLISION_SLOTS = 64
#: Samples, tries and attempts (IK tries, goal candidates, retries): bounded by time rather
#: than memory, capped so that a typo (1e8) is refused instead of running for days.
MAX_TRIES = 1_000_000
MAX_ATTEMPTS = 1000
#: Nesting of TOML tables/arrays and of PDDL parentheses.
MAX_TOML_DEPTH = 32
MAX_PDDL_DEPTH = 32
#: Names that come from files (scene, objects, links, joints) and end up in pages and paths.
SAFE_NAME = re.compile(r"[A-Za-z0-9_.-]+")
SAFE_NAME_TEXT = "letters, digits, '_', '.' or '-'"


def safe_name(value: str, where: str) -> str:
    """``value`` if it is a non-empty name of :data:`SAFE_NAME` characters, else one line."""
    if not isinstance(value, str) or not SAFE_NAME.fullmatch(value) or len(value) > 200:
        shown = repr(value) if len(repr(value)) <= 60 else repr(value)[:57] + "..."
        raise SmmpError(f"{where}: bad name {shown}: use {SAFE_NAME_TEXT} (at most 200)")
    return value


def depth(value: Any) -> int:
    """Nesting depth of tables (dicts) and arrays (lists) in parsed data (a scalar: 0)."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict):
            stack.extend((x, d + 1) for x in v.values())
        elif isinstance(v, list):
            stack.extend((x, d + 1) for x in v)
        else:
            continue
        deepest = max(deepest, d + 1)
    return deepest


def toml_loads(text: str, where: str) -> dict:
    """``tomllib.loads`` with nesting capped at :data:`MAX_TOML_DEPTH`; raises
    :class:`tomllib.TOMLDecodeError` for bad syntax (the caller words it)."""
    try:
        data = tomllib.loads(text)
    except RecursionError:
        raise SmmpError(f"{where}: TOML nested too deeply (more than {MAX_TOML_DEPTH} levels)") from None
    if depth(data) > MAX_TOML_DEPTH:
        raise SmmpError(f"{where}: TOML nested too deeply ({depth(data)} levels; at most {MAX_TOML_DEPTH})")
    return data


def paren_depth(text: str) -> int:
    """Deepest parenthesis nesting of PDDL ``text`` (comments must already be blanked)."""
    d = deepest = 0
    for ch in text:
        if ch == "(":
            d += 1
            deepest = max(deepest, d)
        elif ch == ")":
            d -= 1
    return deepest
