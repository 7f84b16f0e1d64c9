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

from smmp.basegrid import astar, path_length, resample_path, yaw_schedule
from smmp.motion import InitialGuess, MotionProblem, MotionQuery

from smmp_initialisers.initialisers import linear


YAW_JOINT = "base_yaw"
TUCK_FOLD = 0.25  # share of the waypoints the arm takes to fold (and, at the end, to unfold)


def tucked_arm(problem: MotionProblem, q_goal: np.ndarray, waypoints: int, fold: float) -> np.ndarray | None:
    """(T, arm) arm values that fold from the start to the robot's tucked pose over the
    first ``fold`` of the waypoints, stay tucked, and unfold onto the goal over the last
    ``fold``; None without a known tucked pose."""
    if not problem.arm_home:
        return None
    arm = np.asarray(problem.akr.arm_dofs)
    a, h, b = np.asarray(problem.q_start)[arm], np.asarray(problem.arm_home), np.asarray(q_goal)[arm]
    u = np.linspace(0.0, 1.0, waypoints)[:, None]
    out = np.where(u < fold, a + (u / fold) * (h - a), h + 0.0 * u)
    late = u > 1.0 - fold
    return np.where(late, h + ((u - (1.0 - fold)) / fold) * (b - h), out)


class AStarInitialiser:
    def __init__(self, snap_radius: float = 0.45, shortcut: bool = True, max_yaw_step: float = 0.5,
                 free_turning: bool = False, tuck_distance: float = 0.0):
        self.snap_radius = snap_radius
        self.shortcut = shortcut
        self.max_yaw_step = max_yaw_step
        self.free_turning = free_turning
        self.tuck_distance = tuck_distance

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
        if self.tuck_distance > 0 and akr.obj is None and path_length(path.points) >= self.tuck_distance:
            arm = tucked_arm(problem, query.q_goal, waypoints, TUCK_FOLD)
            if arm is not None:  # the hand carries nothing: drive with the arm folded
                W[:, np.asarray(akr.arm_dofs)] = arm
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
