"""Registers the built-in methods (entry point ``methods`` in group ``smmp``).

``akr`` is the paper's SMMP+TO: AKR modelling, a task plan from Fast Downward, the IK
goal of least weighted travel, the A* warm start and trajectory optimisation.
"""

from __future__ import annotations

from smmp.components import Choice, Method
from smmp.hookspecs import hookimpl

#: tuned parameters of the ``akr`` method (measured with `smmp compare`, docs/benchmarks.md). The trajopt
#: defaults are the tuned values; they are repeated here so the method states them.
AKR_TRAJOPT: dict = {"waypoints": 30, "collision_slots": 4, "segment_samples": 0, "retries": 5}
#: refiner parameters: the defaults. (Tried collision_margin 0.035 > the safety distance:
#: it fixed the 4 failing kitchen seeds of the reference run but 50-seed success did not
#: improve, door 68% -> 62%, kitchen 92% -> 90%, so it is not used.)
AKR_REFINER: dict = {}


@hookimpl
def smmp_methods():
    return [Method("akr", {
        "task_planner": Choice("fast-downward"),
        "refiner": Choice("nearest", dict(AKR_REFINER)),
        "initialiser": Choice("astar"),
        "motion_backend": Choice("trajopt", dict(AKR_TRAJOPT)),
    }, summary="SMMP+TO: AKR, Fast Downward, nearest IK goal, A* warm start, trajectory optimisation")]
