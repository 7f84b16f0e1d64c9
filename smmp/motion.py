"""Motion problems, trajectories and the interfaces of the components that solve them.

Plain data crosses every interface: a :class:`MotionProblem` holds the AKR (kinematics,
collision model, chain constraint), the start configuration, the task goal and budgets;
a :class:`Trajectory` is joint names plus waypoints, replayable without the planner.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np


@dataclass(frozen=True)
class JointGoal:
    """``f_task(q)`` = values of named AKR joints (e.g. the door hinge), within ``tolerance``."""

    joints: tuple[str, ...]
    values: tuple[float, ...]
    tolerance: float


@dataclass(frozen=True)
class PoseGoal:
    """``f_task(q)`` = pose of ``link`` (an AKR link frame), near ``pose`` (4x4, world).

    ``position_only`` goals ignore orientation (a tool tip touching a target).
    Tolerances: ``tolerance`` in metres on position, ``angle_tolerance`` in radians.
    """

    link: str
    pose: np.ndarray
    tolerance: float
    angle_tolerance: float = 0.05
    position_only: bool = False


TaskGoal = JointGoal | PoseGoal


@dataclass
class MotionProblem:
    """One action's motion planning problem in the A-Space."""

    action: str
    akr: Any  # smmp.kinematics.akr.AKR
    q_start: np.ndarray
    goal: TaskGoal
    q_goal: np.ndarray | None = None  # goal configuration chosen by the refiner
    safety_distance: float = 0.03
    time_budget: float = 30.0
    grid: Any = None  # smmp.basegrid occupancy grid of the inflated base footprint
    seed: int = 0
    # base-pose region the baselines (BL1/BL2) sample this action's base goal from: the
    # object's ``reach`` region for pick-akr, its ``final`` region (or the one serving the
    # goal) for place-akr; None when the problem folder gives none (smmp.problem.Region)
    base_region: Any = None

    @property
    def joint_names(self) -> list[str]:
        return list(self.akr.compiled.joint_names)


@dataclass
class Trajectory:
    joint_names: list[str]
    waypoints: np.ndarray  # (T, n) in AKR joint order

    def to_dict(self) -> dict:
        return {"joint_names": list(self.joint_names), "waypoints": np.round(self.waypoints, 9).tolist()}


@dataclass
class MotionResult:
    """What a backend returns; its own success claim is checked again by the validator."""

    trajectory: Trajectory | None
    success: bool
    reason: str = ""
    iterations: int = 0
    planning_time_s: float = 0.0
    info: dict = field(default_factory=dict)


class Initialiser(Protocol):
    def initial_trajectory(self, problem: MotionProblem, waypoints: int) -> np.ndarray:
        """Return ``(waypoints, n)`` configurations from ``q_start`` to ``q_goal``."""


class MotionBackend(Protocol):
    def solve(self, problem: MotionProblem, initialiser: Initialiser | None) -> MotionResult:
        """Plan within ``problem.time_budget``; never raise for an unsolvable problem."""


class Deadline:
    """A wall-clock budget that planners poll; ``remaining()`` never goes negative."""

    def __init__(self, seconds: float):
        self.start = time.perf_counter()
        self.seconds = float(seconds)

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def remaining(self) -> float:
        return max(0.0, self.seconds - self.elapsed())

    def expired(self) -> bool:
        return self.elapsed() >= self.seconds
