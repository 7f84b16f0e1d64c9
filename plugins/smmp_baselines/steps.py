"""How the baselines advance the object joint along the base waypoints (docs/reference-setup.md).

BL1 opens the object by a fixed increment per step, ``(target - start) / steps`` (the
reference's ``target / n`` with the object starting at 0). BL2 re-plans the increment at
every step from where the object actually is, ``(target - current) / remaining``, and when
no collision-free arm pose holds the handle at that value it nudges the object joint in
tenths of the step, alternately further and back (``+1, -1, +2, -2, ...`` tenths), up to
100 times.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np


def fixed_step(start: np.ndarray, target: np.ndarray, steps: int) -> np.ndarray:
    """BL1: the same increment at every one of ``steps`` steps."""
    if steps < 1:
        raise ValueError("fixed_step: steps must be >= 1")
    return (np.asarray(target, float) - np.asarray(start, float)) / steps


def remaining_step(current: np.ndarray, target: np.ndarray, remaining: int) -> np.ndarray:
    """BL2: what is left to the target, spread over the ``remaining`` steps (this one included)."""
    if remaining < 1:
        raise ValueError("remaining_step: remaining must be >= 1")
    return (np.asarray(target, float) - np.asarray(current, float)) / remaining


def nudge_offsets(step: np.ndarray, count: int) -> list[np.ndarray]:
    """The offsets BL2 adds to a colliding object value: ``+1, -1, +2, -2, ...`` tenths of
    ``step`` (its direction), ``count`` of them. A zero step nudges by tenths of 0.1 (rad
    or m) in the positive direction of each joint."""
    step = np.asarray(step, float)
    unit = np.where(np.abs(step) > 1e-12, step, 0.1) / 10.0
    out = []
    for k in range(count):
        m = k // 2 + 1
        out.append(unit * (m if k % 2 == 0 else -m))
    return out


def within(current: np.ndarray, target: np.ndarray, tolerance: float) -> bool:
    return bool(np.max(np.abs(np.asarray(current, float) - np.asarray(target, float)), initial=0.0) <= tolerance)


@dataclass
class Walk:
    """What :func:`walk` did: the object values and solutions of the steps it completed."""

    values: list[np.ndarray] = field(default_factory=list)  # object joint values, step 1..k
    solutions: list = field(default_factory=list)  # whatever ``solve`` returned, per completed step
    failed_at: int | None = None  # the step without an acceptable solution (1-based), if any
    timed_out: bool = False
    nudges: int = 0  # nudges tried in all
    nudged_steps: int = 0  # steps completed at a nudged value


def walk(variant: str, start, target, steps: int, solve: Callable[[int, np.ndarray, bool], object | None], *,
         nudges: int = 100, tolerance: float = 0.0, lower=None, upper=None,
         expired: Callable[[], bool] = lambda: False) -> Walk:
    """Advance the object joint from ``start`` to ``target`` in ``steps`` steps.

    ``solve(k, value, nudge)`` returns an acceptable arm solution holding the handle at
    step ``k`` with the object at ``value`` (``nudge`` says whether it is a nudged retry),
    or None. BL1 (``variant == "bl1"``) takes the fixed step and stops at the first step
    without a solution; BL2 takes the remaining step and nudges first. The walk ends early
    once the value is within ``tolerance`` of the target. Values are clipped to
    ``lower``/``upper`` (the joint limits) when given.
    """
    start = np.asarray(start, float)
    target = np.asarray(target, float)
    lo = -np.inf if lower is None else np.asarray(lower, float)
    hi = np.inf if upper is None else np.asarray(upper, float)
    out = Walk()
    inc1 = fixed_step(start, target, steps)
    value = start.copy()
    for k in range(1, steps + 1):
        if expired():
            out.timed_out = True
            out.failed_at = k
            return out
        inc = inc1 if variant == "bl1" else remaining_step(value, target, steps - k + 1)
        cand = np.clip(value + inc, lo, hi)
        sol = solve(k, cand, False)
        if sol is None and variant != "bl1":
            for off in nudge_offsets(inc, nudges):
                if expired():
                    out.timed_out = True
                    break
                nudged = np.clip(cand + off, lo, hi)
                out.nudges += 1
                sol = solve(k, nudged, True)
                if sol is not None:
                    cand = nudged
                    out.nudged_steps += 1
                    break
        if sol is None:
            out.failed_at = k
            return out
        value = cand
        out.values.append(value.copy())
        out.solutions.append(sol)
        if within(value, target, tolerance):
            break
    return out
