"""A*-based initial trajectory (paper, "Motion Planning in A-Space" and appendix
"Trajectory Initialization"): the base x, y follow an A* path on the problem's occupancy
grid of the inflated base footprint (shortcut, resampled by arc length to the waypoint
count); the arm and the object joints are interpolated linearly from the start to the
goal configuration.

The grid inflates obstacles by the base's half *width*: a path through a doorway exists
for a base that passes it lengthwise. With ``free_turning`` the base yaw is not
interpolated blindly: a yaw schedule (``smmp.basegrid.yaw_schedule``) turns the base, along
the path, only where its exact box footprint stays ``safety_distance`` clear of every
obstacle — with the least turning, at most ``max_yaw_step`` per waypoint. It is off by
default: tried on door_corridor, it made seed 0 fail (a self-collision of the arm while
pushing) where the linear yaw succeeds, and on the mirrored door it fixed one seed of three. Without a grid, when A* finds no path, or
when no such schedule exists, it falls back (to the straight line, or to a linear yaw)
and says so in the guess's ``fallback``.
"""

from __future__ import annotations

import numpy as np

from smmp.basegrid import astar, resample_path, yaw_schedule
from smmp.motion import InitialGuess, MotionProblem, MotionQuery

from smmp_initialisers.initialisers import linear


YAW_JOINT = "base_yaw"


class AStarInitialiser:
    def __init__(self, snap_radius: float = 0.45, shortcut: bool = True, max_yaw_step: float = 0.5,
                 free_turning: bool = False):
        self.snap_radius = snap_radius
        self.shortcut = shortcut
        self.max_yaw_step = max_yaw_step
        self.free_turning = free_turning

    def initial_trajectory(self, problem: MotionProblem, query: MotionQuery, waypoints: int) -> InitialGuess:
        W = linear(problem.q_start, query.q_goal, waypoints)
        akr, grid = problem.akr, problem.scene.grid
        if grid is None or len(akr.base_dofs) < 2:
            return InitialGuess(W, "astar: no occupancy grid; interpolated")
        bx, by = int(akr.base_dofs[0]), int(akr.base_dofs[1])
        start = np.array([problem.q_start[bx], problem.q_start[by]])
        goal = np.array([query.q_goal[bx], query.q_goal[by]])
        path = astar(grid, start, goal, snap_radius=self.snap_radius, shortcut=self.shortcut)
        if path is None:
            return InitialGuess(W, "astar: no base path on the grid; interpolated")
        W[:, [bx, by]] = resample_path(path.points, waypoints)
        names = akr.compiled.joint_names
        if not self.free_turning or YAW_JOINT not in names or problem.scene.footprint is None:
            return InitialGuess(W)
        k = names.index(YAW_JOINT)
        yaw = yaw_schedule(problem.scene.footprint, W[:, [bx, by]], W[0, k], W[-1, k],
                           (akr.compiled.lower[k], akr.compiled.upper[k]), self.max_yaw_step,
                           clearance=problem.safety_distance)
        if yaw is None:
            return InitialGuess(W, "astar: no heading keeps the base footprint free along the path; yaw interpolated")
        W[:, k] = yaw
        return InitialGuess(W)
