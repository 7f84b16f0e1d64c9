"""Registers the built-in methods (entry point ``methods`` in group ``smmp``).

``akr`` is the paper's SMMP+TO: AKR modelling, a task plan from Fast Downward, the IK
goal of least weighted travel, the A* warm start and trajectory optimisation.
"""

from __future__ import annotations

from smmp.components import Choice, Method
from smmp.hookspecs import hookimpl

#: tuned trajopt parameters of the ``akr`` method (see docs/bench_akr.py for how)
AKR_TRAJOPT: dict = {}


@hookimpl
def smmp_methods():
    return [Method("akr", {
        "task_planner": Choice("fast-downward"),
        "refiner": Choice("nearest"),
        "initialiser": Choice("astar"),
        "motion_backend": Choice("trajopt", dict(AKR_TRAJOPT)),
    }, summary="SMMP+TO: AKR, Fast Downward, nearest IK goal, A* warm start, trajectory optimisation")]
