"""Registers the built-in methods (entry point ``methods`` in group ``smmp``).

``akr`` is the paper's SMMP+TO: AKR modelling, a task plan from Fast Downward, plan
refinement with look-ahead (Alg. 2), the A* warm start and trajectory optimisation.
"""

from __future__ import annotations

from smmp.components import Choice, Method
from smmp.hookspecs import hookimpl
from smmp.presets import Preset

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


#: the ablation's key-configuration sampling, as close to the authors' as a 2-core machine
#: allows (they sampled up to 100 IK solutions per action and kept K = 15 by k-means++;
#: docs/reference-setup.md): 40 candidates, 15 kept "with down-sampling", all 40 "without"
ABLATION_SAMPLING: dict = {"candidates": 40, "max_tries": 1500}
ABLATION_CLUSTERS = 15


def _akr_refining(**refiner) -> dict:
    return {"method": "akr", "refiner": {**ABLATION_SAMPLING, **refiner}}


@hookimpl
def smmp_presets():
    # paper, "Ablation Studies of Plan Refinement": five settings on the 18-step household
    # task, cumulative success per step, at most 5 goal retries per action
    everything = ABLATION_SAMPLING["candidates"]
    return [Preset(
        "ablation",
        "the paper's plan-refinement ablation: non-SMMP (BL2), l=0 w/o DS, l=2 w/o DS, l=2 w/ DS, l=4 w/ DS",
        problems=("household_serve_clean",),
        stacks={
            "non-SMMP": {"method": "bl2"},
            "l=0 w/o DS": _akr_refining(window=0, clusters=everything, order="random"),
            "l=2 w/o DS": _akr_refining(window=2, clusters=everything),
            "l=2 w/ DS": _akr_refining(window=2, clusters=ABLATION_CLUSTERS),
            "l=4 w/ DS": _akr_refining(window=4, clusters=ABLATION_CLUSTERS),
        },
        trials=30,
        # the paper's 5 retries per action; backtracking (which the paper does not do) fixed
        # at the 2 per plan the study was measured with, whatever the planner's default
        settings={"goal_tries": 5, "backtracks": 2},
    )]
