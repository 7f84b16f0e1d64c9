"""Rebuild each action of a result file as the planner saw it: its AKR and motion problem.

A result file holds joint names and waypoints per action, not the models. The orchestrator's
own steps rebuild them: the world at the plan's start, then per action
``build_action_problem`` (the AKR with its collision model and allowed-collision rules) and
``apply_action`` at the action's last waypoint. So the 3D replay draws, the clearance plot
measures and the exporter times exactly the geometry and limits the validator judged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smmp.actions import PlanningSettings, apply_action, build_action_problem
from smmp.binding import Action, bind_action
from smmp.errors import SmmpError
from smmp.motion import MotionProblem, Trajectory
from smmp.world import WorldState, initial_world

@dataclass(frozen=True)
class ReplayedStep:
    """One action of a result with a trajectory: the motion problem it was planned in."""

    index: int  # position in ``result["steps"]``
    action: str
    success: bool
    spec: Action
    problem: MotionProblem
    trajectory: Trajectory
    world: WorldState  # the world before the action

    @property
    def compiled(self):
        return self.problem.akr.compiled


def step_action(problem, step: dict, where: str) -> Action:
    """The :class:`Action` a step record names (its ``verb``, ``object`` and ``param``),
    checked against the scene like any pinned action."""
    try:
        ground = (str(step["verb"]), (str(step["object"]), str(step["param"])))
    except KeyError as exc:
        raise SmmpError(f"{where}: no {exc.args[0]!r} (a result of an older smmp? plan it again)") from None
    return bind_action(ground, problem.scene.objects, where)


def replay(problem, result: dict, settings: PlanningSettings | None = None, where: str = "result") -> list[ReplayedStep]:
    """The steps of ``result`` that have a trajectory, each in its rebuilt motion problem."""
    settings = settings or PlanningSettings()
    try:
        world = initial_world(problem, tuple(float(v) for v in result["start"]))
    except (TypeError, ValueError, IndexError):
        raise SmmpError(f"{where}: start: expected [x, y, yaw], got {result.get('start')!r}") from None
    if not isinstance(result.get("steps"), list):
        raise SmmpError(f"{where}: steps: expected a list of step records")
    out = []
    for i, step in enumerate(result["steps"]):
        if not isinstance(step, dict) or "action" not in step:
            raise SmmpError(f"{where}: steps[{i}]: not a step record (no 'action')")
        traj = step.get("trajectory")
        if not traj:
            break
        spec = step_action(problem, step, f"{where}: steps[{i}]")
        ap = build_action_problem(problem, world, spec, settings)
        trajectory = _trajectory(traj, ap.problem, f"{where}: steps[{i}].trajectory")
        out.append(ReplayedStep(i, str(step["action"]), bool(step.get("success")), spec, ap.problem, trajectory, world))
        if not step.get("success"):
            break
        world = apply_action(problem, world, ap, trajectory.waypoints[-1])
    return out


def _trajectory(traj, mp: MotionProblem, where: str) -> Trajectory:
    try:
        names = [str(n) for n in traj["joint_names"]]
        W = np.asarray(traj["waypoints"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise SmmpError(f"{where}: expected joint_names and numeric waypoints") from None
    if names != list(mp.joint_names) or W.ndim != 2 or W.shape[1] != len(names) or len(W) == 0:
        raise SmmpError(f"{where}: joints {names} do not match the action's AKR ({', '.join(mp.joint_names)})")
    return Trajectory(names, W)
