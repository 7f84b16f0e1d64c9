"""Registers the built-in refiners."""

from smmp.components import Component, Param
from smmp.hookspecs import hookimpl
from smmp.limits import MAX_ATTEMPTS, MAX_TRIES

from smmp_keyconfigs.nearest import NearestGoal
from smmp_keyconfigs.window import WindowRefiner


@hookimpl
def smmp_refiners():
    return [
        Component("refiner", "nearest", NearestGoal, (
            Param("candidates", "int", 8, "valid IK goals to sample before choosing", min=1, max=MAX_ATTEMPTS),
            Param("max_tries", "int", 300, "IK attempts at most", min=1, max=MAX_TRIES),
            Param("collision_margin", "float", 0.02, "goals keep this clearance (m)", min=0, max=1.0),
            Param("base_clearance", "float", 0.0, "the base body keeps this distance from obstacles (m)", min=0, max=1.0),
        ), summary="least weighted travel among sampled IK goals (no look-ahead, l=0)"),
        Component("refiner", "window", WindowRefiner, (
            Param("window", "int", 1, "look-ahead: following actions considered (the paper's l)", min=0, max=10),
            Param("candidates", "int", 8, "valid IK goals sampled per action (N_c)", min=1, max=MAX_ATTEMPTS),
            Param("clusters", "int", 8, "key configurations kept per action by k-means++ (N_k)", min=1, max=MAX_ATTEMPTS),
            Param("max_tries", "int", 300, "IK attempts per action at most", min=1, max=MAX_TRIES),
            Param("collision_margin", "float", 0.02, "goals keep this clearance (m)", min=0, max=1.0),
            Param("base_clearance", "float", 0.0, "the base body keeps this distance from obstacles (m)", min=0, max=1.0),
            Param("order", "str", "travel", "rank by the least-travel chain, or 'random' (a random valid goal, "
                                            "nothing looked ahead: the ablation's l = 0)", choices=("travel", "random")),
            Param("reuse", "bool", False, "start each action's layer from the goals the last look-ahead sampled "
                                          "for it in every branch and the pose carried along with the object, not "
                                          "only those of the chosen goal's world (faster on two-action tasks, "
                                          "worse on long ones: docs/benchmarks.md)"),
        ), summary="plan refinement (Alg. 2): key configurations over a look-ahead window, least travel"),
    ]
