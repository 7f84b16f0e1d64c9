"""Search statistics from planner logs (Unified Planning only reports the engine's wall time)."""

from __future__ import annotations

import re

_FD = {
    "expanded": (re.compile(r"Expanded (\d+) state"), int),
    "generated": (re.compile(r"Generated (\d+) state"), int),
    "evaluated": (re.compile(r"Evaluated (\d+) state"), int),
    "search_time": (re.compile(r"Search time: ([\d.]+)s"), float),
    "fd_total_time": (re.compile(r"Total time: ([\d.]+)s"), float),
    "translate_time": (re.compile(r"Done! \[[\d.]+s CPU, ([\d.]+)s wall-clock\]"), float),
    "fd_plan_length": (re.compile(r"Plan length: (\d+) step"), int),
}

_ENHSP = {
    "expanded": (re.compile(r"Expanded Nodes:\s*(\d+)"), int),
    "evaluated": (re.compile(r"States Evaluated:\s*(\d+)"), int),
    "search_time": (re.compile(r"Search Time \(msec\):\s*(\d+)"), lambda s: int(s) / 1000.0),
}


def _parse(table, log: str) -> dict:
    out = {}
    for key, (pattern, conv) in table.items():
        hits = pattern.findall(log)
        out[key] = conv(hits[-1]) if hits else None  # the final summary comes last
    return out


def parse_fast_downward_log(log: str) -> dict:
    """Statistics Fast Downward prints: expanded, generated, evaluated, search_time (s), ...

    Fast Downward's own ``Plan length`` line is kept as ``fd_plan_length`` for reference
    only; the plan length smmp reports is the number of actions in the returned plan.
    """
    return _parse(_FD, log)


def parse_enhsp_log(log: str) -> dict:
    """Statistics ENHSP prints: expanded, evaluated (it reports no generated count), search_time (s)."""
    out = _parse(_ENHSP, log)
    out["generated"] = None
    return out


_LAPKT = {
    "generated": (re.compile(r"Nodes generated during search: (\d+)"), int),
    "expanded": (re.compile(r"Nodes expanded during search: (\d+)"), int),
    "search_time": (re.compile(r"^Total time: ([\d.eE+-]+)", re.MULTILINE), float),
    "plan_cost": (re.compile(r"Plan found with cost: ([\d.eE+-]+)"), float),
}
_LAPKT_STAGE = re.compile(r"^Stage #\d+: .*$", re.MULTILINE)


def parse_lapkt_log(log: str) -> list[dict]:
    """Statistics LAPKT's planners print, one dict per search stage, in the order they ran.

    A log with ``Stage #k:`` headers (SIW+ then BFS(f)) gives one dict per stage, otherwise
    the whole log is one stage. Each dict holds ``generated``, ``expanded``, ``search_time``
    (s) and ``plan_cost`` (``None`` when that stage found no plan).
    """
    heads = [m.start() for m in _LAPKT_STAGE.finditer(log)]
    bounds = zip(heads, heads[1:] + [len(log)]) if heads else [(0, len(log))]
    return [_parse(_LAPKT, log[a:b]) for a, b in bounds]
