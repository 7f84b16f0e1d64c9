"""Registers the built-in methods (entry point ``methods`` in group ``smmp``).

``akr`` is the paper's SMMP+TO: AKR modelling, a task plan from Fast Downward, plan
refinement with look-ahead (Alg. 2), the A* warm start and trajectory optimisation.
"""

from __future__ import annotations

from smmp.components import Choice, Method
from smmp.hookspecs import hookimpl

#: trajopt parameters of ``akr`` (measured with `smmp compare`, docs/benchmarks.md). Two
#: perturbed attempts per goal: the orchestrator's fall-back to the next-ranked goal gives
#: more diverse second chances than further perturbations of the same goal (20 seeds each:
#: door 95% both ways, p90 time 10.7 s with 5 attempts vs 5.0 s with 2).
AKR_TRAJOPT: dict = {"waypoints": 30, "collision_slots": 4, "segment_samples": 0, "retries": 2}
#: refiner: look one action ahead (the paper used l = 3 in simulation; our door and drawer
#: tasks have two actions). Raising the goals' clearance (collision_margin 0.035) did not help.
AKR_REFINER: dict = {"window": 1}
#: initialiser: an empty hand whose base drives 1 m or more folds the arm while it drives
#: (measured on the long-horizon scenes, docs/benchmarks.md#long-horizon-scenarios)
AKR_INITIALISER: dict = {"tuck_distance": 1.0}


@hookimpl
def smmp_methods():
    return [Method("akr", {
        "task_planner": Choice("fast-downward"),
        "refiner": Choice("window", dict(AKR_REFINER)),
        "initialiser": Choice("astar", dict(AKR_INITIALISER)),
        "motion_backend": Choice("trajopt", dict(AKR_TRAJOPT)),
    }, summary="SMMP+TO: AKR, Fast Downward, plan refinement (look-ahead), A* warm start, trajectory optimisation")]
