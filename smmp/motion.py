"""Motion problems, trajectories and the interfaces of the components that solve them.

Typed, immutable data crosses every interface: a :class:`MotionProblem` (built once per
world and action) holds the AKR (kinematics, collision model, chain constraint), the start
configuration, the task goal and the scene context; a :class:`MotionQuery` carries what
varies per attempt (goal configuration, budget, seed); a :class:`MotionResult` says
success or a :class:`Failure` kind with its text; a :class:`Trajectory` is joint names
plus waypoints, replayable without the planner.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any, Mapping, Protocol

import numpy as np

if TYPE_CHECKING:  # types only: the contract names them, the core builds them elsewhere
    from smmp.basegrid import BaseFootprint, OccupancyGrid
    from smmp.kinematics.akr import AKR
    from smmp.problem import Region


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


class Failure(str, Enum):
    """Why an action (or a plan) failed: the kind a benchmark counts, beside a text for people."""

    NO_GOAL = "no-goal"  # no valid goal configuration (IK) for the action
    TIMEOUT = "timeout"  # the time budget ran out
    COLLISION = "collision"  # the trajectory collides (validator) or the optimiser ended in collision
    CHAIN = "chain"  # the chain constraint is broken (the hand left the grasp)
    LIMITS = "limits"  # a joint limit is exceeded
    START = "start"  # the trajectory does not start at the start configuration
    GOAL = "goal"  # the last waypoint misses the task goal
    NOT_CONVERGED = "not-converged"  # an optimiser stopped infeasible (the text says which constraint)
    NO_PATH = "no-path"  # a path planner found no path
    NO_IK = "no-ik"  # a step-wise method found no arm pose on the way
    INVALID = "invalid"  # a malformed trajectory (wrong joints, non-finite values)
    TASK_PLAN = "task-plan"  # the task planner found no plan
    ERROR = "error"  # a component raised an exception
    CRASH = "crash"  # the trial's process died (a segfault, an abort, killed for memory)


@dataclass(frozen=True)
class SceneContext:
    """What an action's scene offers planners besides the AKR's collision model.

    ``grid`` is the occupancy grid of the inflated base footprint (A* initialisation,
    reachability of goals); ``footprint`` the base's exact box footprint among the
    obstacles, at any yaw (IK seeds, headings along a path); ``base_region`` is the region the baselines (BL1/BL2) sample
    this action's base goal from (the object's ``reach`` region for pick-akr, its
    ``final`` region, or the one serving the goal, for place-akr), None where the problem
    folder gives none.
    """

    grid: OccupancyGrid | None = None
    footprint: BaseFootprint | None = None
    base_region: Region | None = None


@dataclass(frozen=True, eq=False)
class MotionProblem:
    """One action's motion planning problem in the A-Space, built once and never changed:
    what varies between attempts (goal configuration, budget, seed) is a :class:`MotionQuery`."""

    action: str
    akr: AKR
    q_start: np.ndarray
    goal: TaskGoal
    safety_distance: float = 0.03
    scene: SceneContext = SceneContext()
    # resting contact: pairs (indices into akr.compiled.pair_names) of the placed object and
    # the support its goal rests on. They keep no safety distance (0 instead) and may touch,
    # within smmp.validate.RESTING_TOLERANCE; every other pair keeps the margin
    resting_pairs: tuple[int, ...] = ()
    # the robot's tucked arm (RobotModel.home), in akr.arm_dofs order: where an initialiser
    # may fold the arm while the base drives (empty: unknown)
    arm_home: tuple[float, ...] = ()

    @property
    def joint_names(self) -> list[str]:
        return list(self.akr.compiled.joint_names)


@dataclass(frozen=True, eq=False)
class MotionQuery:
    """One attempt at a :class:`MotionProblem`: towards ``q_goal`` (chosen by the refiner)
    within ``time_budget`` seconds, random choices seeded by ``seed``.

    ``alternatives`` are the refiner's next-ranked goal configurations, best first. Every
    one of them reaches the task goal, so a backend that plans towards a set of goals at
    once (RRT-Connect growing a tree from each) may end at any of them; a backend that
    plans towards one goal ignores them. The trajectory's last waypoint says which."""

    q_goal: np.ndarray
    time_budget: float = 30.0
    seed: int = 0
    alternatives: tuple[np.ndarray, ...] = ()


@dataclass(frozen=True, eq=False)
class Trajectory:
    joint_names: tuple[str, ...]
    waypoints: np.ndarray  # (T, n) in AKR joint order

    def __post_init__(self):
        object.__setattr__(self, "joint_names", tuple(self.joint_names))

    def to_dict(self) -> dict:
        return {"joint_names": list(self.joint_names), "waypoints": np.round(self.waypoints, 9).tolist()}


@dataclass(frozen=True, eq=False)
class InitialGuess:
    """An initialiser's answer: ``(T, n)`` waypoints, and ``fallback`` saying why it gave a
    simpler trajectory than its own (empty when it did not fall back)."""

    waypoints: np.ndarray
    fallback: str = ""


@dataclass(frozen=True, eq=False)
class MotionResult:
    """What a backend returns; its own success claim is checked again by the validator.
    ``failure`` is set exactly when ``success`` is False; ``info`` is the backend's own
    report (iterations, attempts, notes)."""

    trajectory: Trajectory | None
    success: bool
    failure: Failure | None = None
    reason: str = ""
    iterations: int = 0
    planning_time_s: float = 0.0
    info: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if self.success == (self.failure is not None):
            raise ValueError("MotionResult: failure must be given exactly when success is False")


def failed(failure: Failure, reason: str, trajectory: Trajectory | None = None, **kw) -> MotionResult:
    """A failed :class:`MotionResult` of kind ``failure``."""
    return MotionResult(trajectory, False, failure, reason, **kw)


class Initialiser(Protocol):
    def initial_trajectory(self, problem: MotionProblem, query: MotionQuery, waypoints: int) -> InitialGuess:
        """``(waypoints, n)`` configurations from ``problem.q_start`` to ``query.q_goal``."""


class MotionBackend(Protocol):
    def solve(self, problem: MotionProblem, query: MotionQuery, initialiser: Initialiser | None) -> MotionResult:
        """Plan within ``query.time_budget``; never raise for an unsolvable problem."""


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
