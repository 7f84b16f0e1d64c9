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
