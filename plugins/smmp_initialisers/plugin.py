"""Registers the built-in initialisers."""

from smmp.components import Component, Param
from smmp.hookspecs import hookimpl

from smmp_initialisers.astar import AStarInitialiser
from smmp_initialisers.initialisers import Interpolated, Stationary


@hookimpl
def smmp_initialisers():
    return [
        Component("initialiser", "stationary", Stationary, summary="all waypoints at the start"),
        Component("initialiser", "interpolated", Interpolated, summary="joint-space line start -> goal"),
        Component("initialiser", "astar", AStarInitialiser, (
            Param("snap_radius", "float", 0.45, "start/goal in a blocked cell snap to a free one this close (m)"),
            Param("shortcut", "bool", True, "shortcut the A* cell path"),
        ), summary="base x, y along an A* path on the occupancy grid; yaw, arm, object interpolated"),
    ]
