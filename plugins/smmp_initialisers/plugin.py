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
            Param("snap_radius", "float", 0.45, "start/goal in a blocked cell snap to a free one this close (m)", min=0, max=10.0),
            Param("shortcut", "bool", True, "shortcut the A* cell path"),
            Param("max_yaw_step", "float", 0.5, "largest heading change between waypoints (rad) of the yaw schedule", min=0, max=6.3, min_open=True),
            Param("free_turning", "bool", False,
                  "turn the base only where its box footprint stays clear (else: yaw interpolated linearly)"),
            Param("tuck_distance", "float", 0.0,
                  "an empty hand whose base path is at least this long (m) folds the arm to the robot's "
                  "tucked pose while driving (0: never)", min=0, max=1000.0),
        ), summary="base x, y along an A* path on the occupancy grid, yaw where the base box fits; arm, object interpolated"),
    ]
