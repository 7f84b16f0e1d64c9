"""Registers the baselines (entry point ``baselines`` in group ``smmp``): the ``region``
refiner, the ``bl1`` and ``bl2`` motion backends and the methods ``bl1`` and ``bl2``."""

from __future__ import annotations

from smmp.components import Choice, Component, Method, Param
from smmp.hookspecs import hookimpl
from smmp.limits import MAX_ATTEMPTS, MAX_TRIES, MAX_WAYPOINTS


def _region(**params):
    from smmp_baselines.region import RegionGoal

    return RegionGoal(**params)


def _backend(variant: str):
    def factory(**params):
        from smmp_baselines.backend import BaselineBackend

        return BaselineBackend(variant=variant, **params)

    return factory


def backend_params(variant: str) -> tuple[Param, ...]:
    from smmp_baselines.backend import BaselineSettings

    d = BaselineSettings(variant=variant)
    common = (
        Param("waypoints", "int", d.waypoints, "base waypoints of the reach path and of the opening walk (steps = waypoints - 1)", min=2, max=MAX_WAYPOINTS),
        Param("arm_waypoints", "int", d.arm_waypoints, "waypoints of the arm's reach to the handle or its placing motion (base fixed)", min=2, max=MAX_WAYPOINTS),
        Param("ik_attempts", "int", d.ik_attempts, "arm IK attempts per opening step (authors: 200)", min=1, max=MAX_TRIES),
        Param("accept_within", "float", d.accept_within, "an IK solution moving no arm joint more than this (rad) from the previous pose ends the attempts", min=0),
        Param("clearance", "float", d.clearance, "distance (m) an accepted arm pose keeps from what the baseline checks against", min=0, max=1.0),
        Param("stop_fraction", "float", d.stop_fraction, "stop the walk once the object joint is within this fraction of the goal tolerance", min=0, max=1),
        Param("smooth", "bool", d.smooth, "smooth the A* base path by trajectory optimisation"),
        Param("smooth_iterations", "int", d.smooth_iterations, "SQP iterations of each smoothing", min=0, max=MAX_ATTEMPTS),
        Param("safety_distance", "float", d.safety_distance, "d_safe of the smoothing (m); <= 0: the problem's", max=1.0),
        Param("snap_radius", "float", d.snap_radius, "A*: a start/goal in a blocked cell snaps to a free cell this close (m)", min=0, max=10.0),
    )
    if variant == "bl1":
        return common
    return common + (
        Param("nudges", "int", d.nudges, "object-joint nudges (tenths of the step) per colliding step (authors: 100)", min=0, max=MAX_ATTEMPTS),
        Param("nudge_attempts", "int", d.nudge_attempts, "arm IK attempts per nudge", min=1, max=MAX_TRIES),
    )


@hookimpl
def smmp_refiners():
    return [Component("refiner", "region", _region, (
        Param("max_solutions", "int", 50, "collision-free IK solutions to collect (authors: 50)", min=1, max=MAX_ATTEMPTS),
        Param("max_tries", "int", 20000, "IK tries at most (authors: 20 000)", min=1, max=MAX_TRIES),
        Param("collision_margin", "float", 0.02, "goals keep this clearance (m)", min=0, max=1.0),
        Param("arm_spread", "float", 0.5, "std. dev. (rad) of the arm seeds around the current arm pose", min=0),
        Param("inside_region", "bool", True, "discard solutions whose base left the region"),
        Param("move_base", "bool", False, "whole-body IK from the region seed (the reference); False: the base stays at the sampled pose"),
        Param("derive", "bool", True, "where the scene gives no region for the action, derive one from IK reachability"),
        Param("derive_goals", "int", 30, "IK goal configurations a derived region is built from", min=1, max=MAX_ATTEMPTS),
        Param("derive_tries", "int", 600, "IK tries at most for a derived region", min=1, max=MAX_TRIES),
        Param("arrival_clear", "bool", True, "reaching and carrying: reject base poses where the robot, arm and load as they are, collides"),
    ), summary="baselines: base goal sampled from the object's reach/final region (or one derived from IK reachability), IK")]


@hookimpl
def smmp_motion_backends():
    return [
        Component("motion_backend", "bl1", _backend("bl1"), backend_params("bl1"), unused=("initialiser",),
                  summary="BL1: A* + smoothed base path, then the arm (reach, place; per-waypoint arm IK when opening, fixed object step)"),
        Component("motion_backend", "bl2", _backend("bl2"), backend_params("bl2"), unused=("initialiser",),
                  summary="BL2: BL1 plus robot-object collision checks, remaining-step advance, object-joint nudging"),
    ]


@hookimpl
def smmp_methods():
    def method(name: str, summary: str) -> Method:
        return Method(name, {
            "task_planner": Choice("fast-downward"),
            "refiner": Choice("region"),
            "initialiser": Choice("stationary"),  # unused: the baselines build their own base path
            "motion_backend": Choice(name),
        }, summary=summary)

    return [
        method("bl1", "Baseline 1: base and arm planned separately (A* + smoothing, per-waypoint arm IK)"),
        method("bl2", "Baseline 2: BL1 + robot-object collision avoidance by object-joint nudging"),
    ]
