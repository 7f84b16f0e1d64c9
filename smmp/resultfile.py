"""The result file's own schema: what ``smmp show`` and ``smmp export`` accept.

A result file (``smmp plan --out``, ``PlanResult.to_dict``) is read back from disk, where
anything may have happened to it, so it is checked field by field before any of it is used:
the layout ``version``, the problem's name and content hash, the start, and every step's
action and trajectory (joint names, a rectangular table of finite numbers). A field that
is wrong gives one :class:`SmmpError` line naming the file and the field; keys this
schema does not know are ignored (a newer smmp may add some). The problem folder is then
matched by the content hash (:func:`smmp.locate.result_problem`).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

from smmp.errors import SmmpError
from smmp.limits import MAX_COORDINATE_M, MAX_WAYPOINTS, safe_name
from smmp.orchestrator import RESULT_VERSION

HASH_RE = re.compile(r"sha256:[0-9a-f]{64}")
#: A backend may return more waypoints than it was asked for (RRT-Connect densifies chords).
MAX_RESULT_WAYPOINTS = 100 * MAX_WAYPOINTS


def _kind(v: Any) -> str:
    if isinstance(v, bool):
        return "a boolean"
    if v is None:
        return "null"
    if isinstance(v, (int, float)):
        return f"the number {v!r}"
    if isinstance(v, str):
        return "a string" if len(v) > 40 else f"the string {v!r}"
    return {dict: "an object", list: "a list"}.get(type(v), type(v).__name__)


class _Checker:
    def __init__(self, where: str):
        self.where = where

    def fail(self, fld: str, what: str):
        raise SmmpError(f"{self.where}: {fld}: {what}")

    def need(self, d: dict, key: str, fld: str):
        if key not in d:
            self.fail(fld + key, "missing (required in a result file)")
        return d[key]

    def string(self, v, fld: str, optional: bool = False) -> None:
        if not (isinstance(v, str) or (optional and v is None)):
            self.fail(fld, f"expected a string, got {_kind(v)}")

    def boolean(self, v, fld: str) -> None:
        if not isinstance(v, bool):
            self.fail(fld, f"expected true or false, got {_kind(v)}")

    def number(self, v, fld: str, optional: bool = False, nonnegative: bool = False) -> None:
        if optional and v is None:
            return
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(fld, f"expected a finite number, got {_kind(v)}")
        if nonnegative and v < 0:
            self.fail(fld, f"expected a number >= 0, got {v!r}")

    def table(self, v, fld: str) -> None:
        if not isinstance(v, dict):
            self.fail(fld, f"expected an object, got {_kind(v)}")


def validate_result(data: Any, where: str) -> dict:
    """``data`` (a parsed result file) if it follows the schema, else one line saying where not."""
    c = _Checker(where)
    if not isinstance(data, dict):
        raise SmmpError(f"{where}: not an smmp plan result (expected a JSON object, got {_kind(data)})")
    if "version" not in data and "steps" not in data:
        raise SmmpError(f"{where}: not an smmp plan result (no 'version', no 'steps')")
    version = c.need(data, "version", "")
    if isinstance(version, bool) or version != RESULT_VERSION:
        c.fail("version", f"{_kind(version)} is not a result layout this smmp reads (version {RESULT_VERSION}); "
                          "plan it again")
    safe_name(c.need(data, "problem", ""), f"{where}: problem")
    digest = c.need(data, "problem_hash", "")
    if not isinstance(digest, str) or not HASH_RE.fullmatch(digest):
        c.fail("problem_hash", f"expected 'sha256:' and 64 hex digits, got {_kind(digest)}")
    c.string(data.get("problem_path"), "problem_path", optional=True)
    c.string(c.need(data, "method", ""), "method")
    seed = data.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        c.fail("seed", f"expected a non-negative integer, got {_kind(seed)}")
    start = c.need(data, "start", "")
    if not isinstance(start, list) or len(start) != 3:
        c.fail("start", f"expected [x, y, yaw], got {_kind(start)}")
    for i, v in enumerate(start):
        c.number(v, f"start[{i}]")
        if abs(v) > MAX_COORDINATE_M:
            c.fail(f"start[{i}]", f"{v:g} is out of range (|value| at most {MAX_COORDINATE_M:g})")
    c.boolean(c.need(data, "success", ""), "success")
    for key in ("failure", "failure_kind", "timing_error"):
        c.string(data.get(key), key, optional=True)
    c.string(data.get("failure_reason", ""), "failure_reason")
    for key in ("planning_time_s", "base_effort_m", "arm_effort_rad"):
        c.number(data.get(key), key, optional=True)
    for key in ("task_plan", "stack"):
        if key in data:
            c.table(data[key], key)
    steps = c.need(data, "steps", "")
    if not isinstance(steps, list):
        c.fail("steps", f"expected a list of step records, got {_kind(steps)}")
    for i, step in enumerate(steps):
        _step(c, step, f"steps[{i}]")
    return data


def _step(c: _Checker, step, fld: str) -> None:
    if not isinstance(step, dict):
        c.fail(fld, f"expected a step record (an object), got {_kind(step)}")
    for key in ("action", "verb", "object", "param"):
        c.string(c.need(step, key, f"{fld}."), f"{fld}.{key}")
    c.boolean(c.need(step, "success", f"{fld}."), f"{fld}.success")
    c.string(step.get("failure"), f"{fld}.failure", optional=True)
    c.string(step.get("failure_reason", ""), f"{fld}.failure_reason")
    for key in ("base_effort_m", "arm_effort_rad"):
        c.number(step.get(key), f"{fld}.{key}", optional=True)
    c.number(step.get("duration_s"), f"{fld}.duration_s", optional=True, nonnegative=True)
    for key in ("timings", "info"):
        if key in step:
            c.table(step[key], f"{fld}.{key}")
    traj = step.get("trajectory")
    if traj is None:
        return
    tf = f"{fld}.trajectory"
    c.table(traj, tf)
    names = c.need(traj, "joint_names", f"{tf}.")
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        c.fail(f"{tf}.joint_names", f"expected a non-empty list of joint names, got {_kind(names)}")
    rows = c.need(traj, "waypoints", f"{tf}.")
    if not isinstance(rows, list) or not rows:
        c.fail(f"{tf}.waypoints", f"expected a non-empty list of waypoints, got {_kind(rows)}")
    if len(rows) > MAX_RESULT_WAYPOINTS:
        c.fail(f"{tf}.waypoints", f"{len(rows)} waypoints; at most {MAX_RESULT_WAYPOINTS}")
    for t, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != len(names):
            c.fail(f"{tf}.waypoints[{t}]", f"expected {len(names)} numbers (one per joint name), got {_kind(row)}"
                   + (f" of {len(row)}" if isinstance(row, list) else ""))
        for v in row:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                c.fail(f"{tf}.waypoints[{t}]", f"expected finite numbers, got {_kind(v)}")
            if abs(v) > MAX_COORDINATE_M:
                c.fail(f"{tf}.waypoints[{t}]", f"{v:g} is out of range (|value| at most {MAX_COORDINATE_M:g})")


def load_result(path: str | Path) -> dict:
    """Read and check a result file (see the module's docstring)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SmmpError(f"{path}: result file not found") from None
    except IsADirectoryError:
        raise SmmpError(f"{path}: is a folder, not a result file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SmmpError(f"{path}: cannot read result file: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SmmpError(f"{path}: not a JSON result file: {exc}") from None
    except RecursionError:
        raise SmmpError(f"{path}: not a result file: JSON nested too deeply") from None
    return validate_result(data, str(path))
