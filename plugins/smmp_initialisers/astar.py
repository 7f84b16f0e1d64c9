"""A*-based initial trajectory (paper, "Motion Planning in A-Space" and appendix
"Trajectory Initialization"): the base x, y follow an A* path on the problem's occupancy
grid of the inflated base footprint (shortcut, resampled by arc length to the waypoint
count); the base yaw, the arm and the object joints are interpolated linearly from the
start to the goal configuration. Without a grid, or when A* finds no path, it falls back
to the straight line (``Interpolated``) and records why in ``last_note``.
"""

from __future__ import annotations

import numpy as np

from smmp.basegrid import astar, resample_path
from smmp.motion import MotionProblem

from smmp_initialisers.initialisers import Interpolated, linear


class AStarInitialiser:
    def __init__(self, snap_radius: float = 0.45, shortcut: bool = True):
        self.snap_radius = snap_radius
        self.shortcut = shortcut
        self.last_note = ""

    def initial_trajectory(self, problem: MotionProblem, waypoints: int) -> np.ndarray:
        self.last_note = ""
        line = Interpolated().initial_trajectory(problem, waypoints)
        akr = problem.akr
        if problem.q_goal is None:
            self.last_note = "astar: no goal configuration; interpolated"
            return line
        if problem.grid is None or len(akr.base_dofs) < 2:
            self.last_note = "astar: no occupancy grid; interpolated"
            return line
        bx, by = int(akr.base_dofs[0]), int(akr.base_dofs[1])
        start = np.array([problem.q_start[bx], problem.q_start[by]])
        goal = np.array([problem.q_goal[bx], problem.q_goal[by]])
        path = astar(problem.grid, start, goal, snap_radius=self.snap_radius, shortcut=self.shortcut)
        if path is None:
            self.last_note = "astar: no base path on the grid; interpolated"
            return line
        W = linear(problem.q_start, problem.q_goal, waypoints)
        W[:, [bx, by]] = resample_path(path.points, waypoints)
        return W
