"""Registers the built-in refiners."""

from smmp.components import Component, Param
from smmp.hookspecs import hookimpl

from smmp_refine.nearest import NearestGoal


@hookimpl
def smmp_refiners():
    return [
        Component("refiner", "nearest", NearestGoal, (
            Param("candidates", "int", 8, "valid IK goals to sample before choosing"),
            Param("max_tries", "int", 300, "IK attempts at most"),
            Param("collision_margin", "float", 0.02, "goals keep this clearance (m)"),
        ), summary="least weighted travel among sampled IK goals (no look-ahead, l=0)"),
    ]
