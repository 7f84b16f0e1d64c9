"""A*-based initial trajectory (paper, "Motion Planning in A-Space" and appendix
"Trajectory Initialization"): the base x, y follow an A* path on the problem's occupancy
grid of the inflated base footprint (shortcut, resampled by arc length to the waypoint
count); the base yaw, the arm and the object joints are interpolated linearly from the
start to the goal configuration. Without a grid, or when A* finds no path, it falls back
to the straight line (``Interpolated``) and says so in the guess's ``fallback``.
"""

from __future__ import annotations

import numpy as np

from smmp.basegrid import astar, resample_path
from smmp.motion import InitialGuess, MotionProblem, MotionQuery

from smmp_initialisers.initialisers import linear


class AStarInitialiser:
    def __init__(self, snap_radius: float = 0.45, shortcut: bool = True):
        self.snap_radius = snap_radius
        self.shortcut = shortcut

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
        return InitialGuess(W)
