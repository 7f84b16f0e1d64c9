"""Registers the ``rrt-connect`` motion backend and the ``rrtc`` method (entry point ``ompl``).

OMPL itself is imported only when a backend solves something, so listing plugins stays cheap.
"""

from __future__ import annotations

from smmp.components import Choice, Component, Method, Param
from smmp.hookspecs import hookimpl
from smmp.limits import MAX_ARENA_SIDE_M, MAX_ATTEMPTS, MAX_WAYPOINTS

from smmp_ompl.backend import BASE_BOUNDS, SPACES, RRTConnectBackend, RRTConnectSettings


def params() -> tuple[Param, ...]:
    d = RRTConnectSettings()
    return (
        Param("waypoints", "int", d.waypoints, "at least this many waypoints (constrained paths get more where "
                                               "chords would leave the manifold)", min=2, max=MAX_WAYPOINTS),
        Param("time_limit", "float", d.time_limit, "seconds per action, capped by the action's budget; "
                                                   "<= 0: the budget (the paper used 300 s)"),
        Param("clearance", "float", d.clearance, "valid states keep this distance from obstacles and own links (m); "
                                                 "lowered to 90% of the start/goal clearance if needed", min=0, max=1.0),
        Param("resolution", "float", d.resolution, "joint-space length between OMPL's motion checks (rad, m)", min=0, min_open=True),
        Param("delta", "float", d.delta, "step along the manifold of constrained motions, also its collision-check spacing", min=0, min_open=True),
        Param("base_bounds", "str", d.base_bounds, "base x/y sampling bounds: a box around start and goal, or the "
                                                   "arena", choices=BASE_BOUNDS),
        Param("base_padding", "float", d.base_padding, "padding of the 'box' base bounds around start and goal (m)", min=0, max=MAX_ARENA_SIDE_M),
        Param("constrained_space", "str", d.constrained_space, "OMPL constrained state space for a chain "
                                                               "constraint", choices=SPACES),
        Param("constraint_tolerance", "float", d.constraint_tolerance, "OMPL's projection tolerance on h_chain", min=0, min_open=True),
        Param("range", "float", d.range, "RRT-Connect step length; <= 0: OMPL's default (atlas: rho_s)"),
        Param("atlas_rho", "float", d.atlas_rho, "atlas chart radius; <= 0: OMPL's default (0.1)"),
        Param("atlas_epsilon", "float", d.atlas_epsilon, "atlas chart validity distance; <= 0: OMPL's default (0.05)"),
        Param("atlas_exploration", "float", d.atlas_exploration, "atlas: share of samples that grow the atlas, "
                                                                 "in (0, 1); otherwise OMPL's default (0.75)"),
        Param("simplify_time", "float", d.simplify_time, "seconds at most for OMPL's path simplification", min=0),
        Param("chord_tolerance", "float", d.chord_tolerance, "chain error allowed on straight chords between "
                                                             "waypoints (validator: 2e-2)", min=0, min_open=True),
        Param("attempts", "int", d.attempts, "planning attempts when the validator rejects a path", min=1, max=MAX_ATTEMPTS),
        Param("wrap_goal", "bool", d.wrap_goal, "shift revolute goal values by 2 pi (same pose) towards the start "
                                                "where the limits allow"),
        Param("max_goals", "int", d.max_goals, "goal configurations planned towards at once (the refiner's "
                                               "ranked goals, best first)", min=1, max=MAX_ATTEMPTS),
    )


@hookimpl
def smmp_motion_backends():
    return [Component("motion_backend", "rrt-connect", RRTConnectBackend, params(),
                      summary="OMPL RRT-Connect on the AKR joint space (Atlas/projected constrained planning "
                              "for chain constraints)", unused=("initialiser",))]


@hookimpl
def smmp_methods():
    # RRT-Connect needs no initial trajectory; a stack names an initialiser all the same.
    return [Method("rrtc", {
        "task_planner": Choice("fast-downward"),
        "refiner": Choice("nearest"),
        "initialiser": Choice("interpolated"),
        "motion_backend": Choice("rrt-connect"),
    }, summary="SMMP+RC: AKR, Fast Downward, nearest IK goal, OMPL RRT-Connect on the constrained A-Space")]
