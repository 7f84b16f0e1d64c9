"""Trajectory metrics as the paper's authors computed them (docs/reference-setup.md, "Metrics").

Base effort: sum of L1 norms of consecutive base (x, y) differences, yaw excluded.
Arm effort: sum over arm joints of cumulative absolute joint displacement.
"""

from __future__ import annotations

import numpy as np


def base_effort(waypoints: np.ndarray, base_xy: np.ndarray) -> float:
    """``base_xy``: column indices of the base x and y joints."""
    if len(waypoints) < 2 or len(base_xy) == 0:
        return 0.0
    return float(np.abs(np.diff(waypoints[:, base_xy], axis=0)).sum())


def arm_effort(waypoints: np.ndarray, arm: np.ndarray) -> float:
    if len(waypoints) < 2 or len(arm) == 0:
        return 0.0
    return float(np.abs(np.diff(waypoints[:, arm], axis=0)).sum())


def cumulative_success(step_success: list[bool]) -> list[float]:
    """Per step: 1.0 while every step so far succeeded, else 0.0 (average over trials)."""
    out, ok = [], True
    for s in step_success:
        ok = ok and bool(s)
        out.append(1.0 if ok else 0.0)
    return out


def cumulative_rates(rows: list[dict]) -> dict[tuple[str, str], list[float]]:
    """Per (problem, method): the percentage of trials whose first k steps all succeeded,
    for k = 1 .. the longest plan (a trial that stopped earlier counts as failed from
    there on; a trial without a task plan fails every step)."""
    out: dict[tuple[str, str], list[float]] = {}
    for key in sorted({(r["problem"], r["method"]) for r in rows}):
        rs = [r for r in rows if (r["problem"], r["method"]) == key]
        n_steps = max((len(r.get("actions") or []) for r in rs), default=0)
        if n_steps == 0:
            continue
        per_trial = [cumulative_success((list(r.get("step_success") or []) + [False] * n_steps)[:n_steps]) for r in rs]
        out[key] = [100.0 * sum(t[k] for t in per_trial) / len(rs) for k in range(n_steps)]
    return out
