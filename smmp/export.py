"""Timed trajectories of a plan result, as files a robot controller can replay.

Every successful action is rebuilt (:mod:`smmp.replay`) and time-parameterised within its
AKR's joint limits (:mod:`smmp.timing`). Two formats:

- ``json``: per action a ROS ``trajectory_msgs/JointTrajectory`` (``joint_names`` and
  ``points`` with ``positions``, ``velocities``, ``accelerations``, ``time_from_start``
  ``{sec, nanosec}``), next to the action's name, ``duration_s``, the limits used and each
  point's place on the validated path (``path_index``, fractional waypoint index);
- ``csv``: one row per action, sample and joint (``action_index, action, time_s,
  path_index, joint, position, velocity, acceleration``), easy to load into a dataframe.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass

import numpy as np

from smmp.errors import SmmpError
from smmp.replay import ReplayedStep, replay
from smmp.timing import ACCEL_RAMP_S, DEFAULT_DT, TimedTrajectory, action_limits, time_parameterise

FORMATS = ("csv", "json")


@dataclass(frozen=True)
class TimedStep:
    step: ReplayedStep
    timed: TimedTrajectory
    velocity: np.ndarray  # limits used, in the step's joint order
    acceleration: np.ndarray


FALLBACK_S = 0.1  # s per waypoint for a failed action TOPP-RA cannot time (replay only)


def timed_steps(problem, result: dict, dt: float = DEFAULT_DT, where: str = "result",
                failed: bool = False) -> list[TimedStep]:
    """Every successful action of ``result``, time-parameterised within its limits.

    With ``failed``, the failed action that ended the plan is included too (to be shown, not
    executed); when TOPP-RA cannot time it, its waypoints are ``FALLBACK_S`` apart.
    """
    out = []
    for s in replay(problem, result, where=where):
        if not (s.success or failed):
            continue
        vel, acc = action_limits(s.compiled, problem.robot)
        try:
            timed = time_parameterise(s.trajectory, vel, acc, dt=dt,
                                      position_limits=(s.compiled.lower, s.compiled.upper))
        except SmmpError:
            if s.success:
                raise
            timed = _evenly_timed(s.trajectory)
        out.append(TimedStep(s, timed, vel, acc))
    return out


def _evenly_timed(traj) -> TimedTrajectory:
    W = np.asarray(traj.waypoints, dtype=float)
    z = np.zeros_like(W)
    return TimedTrajectory(tuple(traj.joint_names), FALLBACK_S * np.arange(len(W), dtype=float), W, z, z,
                           np.arange(len(W), dtype=float))


def _limits(values: np.ndarray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in values]


def to_json(result: dict, steps: list[TimedStep]) -> str:
    doc = {
        "problem": result["problem"], "method": result.get("method"), "seed": result.get("seed"),
        "success": result.get("success"),
        "acceleration_default": f"velocity limit / {ACCEL_RAMP_S:g} s for joints without an acceleration limit",
        "actions": [{
            "index": t.step.index, "action": t.step.action, "duration_s": round(t.timed.duration, 6),
            "limits": {"velocity": _limits(t.velocity), "acceleration": _limits(t.acceleration)},
            "path_index": np.round(t.timed.path_index, 9).tolist(),
            "trajectory": t.timed.to_dict(),
        } for t in steps],
    }
    return json.dumps(doc, indent=1)


def to_csv(steps: list[TimedStep]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["action_index", "action", "time_s", "path_index", "joint", "position", "velocity", "acceleration"])
    for t in steps:
        tt = t.timed
        for k, time in enumerate(tt.times):
            for j, name in enumerate(tt.joint_names):
                w.writerow([t.step.index, t.step.action, f"{time:.6f}", f"{tt.path_index[k]:.9f}", name,
                            f"{tt.positions[k, j]:.9g}", f"{tt.velocities[k, j]:.9g}", f"{tt.accelerations[k, j]:.9g}"])
    return buf.getvalue()


def with_durations(result: dict, steps: list[TimedStep]) -> dict:
    """A copy of ``result`` whose timed steps carry ``duration_s``."""
    durations = {t.step.index: round(t.timed.duration, 6) for t in steps}
    out = dict(result)
    out["steps"] = [({**s, "duration_s": durations[i]} if i in durations else s) for i, s in enumerate(result["steps"])]
    return out
