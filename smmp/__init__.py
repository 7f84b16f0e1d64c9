"""smmp: Sequential Mobile Manipulation Planning on Augmented Kinematic Representations.

The way in is :class:`smmp.Planner` (see :mod:`smmp.planner`)::

    import smmp
    result = smmp.Planner("door_corridor", method="akr").plan(seed=0)

The public names below are imported on first use, so ``import smmp`` (and the CLI's
start-up) stays cheap.
"""

__version__ = "0.1.0"

_EXPORTS = {
    "Planner": "smmp.planner",
    "TaskPlan": "smmp.planner",
    "PlanResult": "smmp.orchestrator",
    "StepRecord": "smmp.orchestrator",
    "PlanningSettings": "smmp.actions",
    "ActionProblem": "smmp.actions",
    "Action": "smmp.binding",
    "Failure": "smmp.motion",
    "MotionProblem": "smmp.motion",
    "MotionQuery": "smmp.motion",
    "MotionResult": "smmp.motion",
    "Trajectory": "smmp.motion",
    "Validation": "smmp.validate",
    "load_problem": "smmp.problem",
    "find_problem": "smmp.locate",
    "SmmpError": "smmp.errors",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'smmp' has no attribute {name!r}")
