"""The task function ``f_task`` of a motion problem: residuals, Jacobians and goal tests.

Shared by the IK goal sampler, every motion backend and the validator, so that they all
agree on what "goal reached" means.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from smmp.motion import JointGoal, PoseGoal, TaskGoal


def joint_indices(akr, names) -> np.ndarray:
    """Indices of the joints ``names`` in ``q`` (read-only). Kept per model and names: IK asks
    for a joint goal's indices at every iteration of every seed."""
    key = ("joint_indices", tuple(names))
    idx = akr.compiled.cache.get(key)
    if idx is None:
        order = list(akr.compiled.joint_names)
        idx = np.array([order.index(n) for n in names], dtype=int)
        idx.flags.writeable = False
        akr.compiled.cache[key] = idx
    return idx


def _joint_rows(akr, names) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the joints ``names`` and the (constant, read-only) Jacobian of their values."""
    key = ("joint_rows", tuple(names))
    rows = akr.compiled.cache.get(key)
    if rows is None:
        idx = joint_indices(akr, names)
        J = np.zeros((len(idx), akr.compiled.nq))
        J[np.arange(len(idx)), idx] = 1.0
        J.flags.writeable = False
        rows = akr.compiled.cache[key] = (idx, J)
    return rows


def task_residual(akr, q: np.ndarray, goal: TaskGoal) -> tuple[np.ndarray, np.ndarray]:
    """Residual ``r(q)`` (zero at the goal) and its Jacobian ``dr/dq``.

    Joint goals: ``q[j] - value``. Position goals: world position error. Pose goals:
    ``log6(T_goal^-1 T(q))`` in the link's local frame, with ``Jlog6 @ J_local``.
    """
    if isinstance(goal, JointGoal):
        idx, J = _joint_rows(akr, goal.joints)
        return q[idx] - np.asarray(goal.values), J
    T = akr.compiled.link_pose(q, goal.link)
    if goal.position_only:
        Jw = akr.compiled.frame_jacobian(q, goal.link, pin.LOCAL_WORLD_ALIGNED)
        return T[:3, 3] - goal.pose[:3, 3], Jw[:3]
    M = pin.SE3(goal.pose).actInv(pin.SE3(T))
    Jl = akr.compiled.frame_jacobian(q, goal.link, pin.LOCAL)
    return pin.log6(M).vector, pin.Jlog6(M) @ Jl


def goal_error(akr, q: np.ndarray, goal: TaskGoal) -> tuple[float, float]:
    """(position-or-joint error, angular error) in the goal's own units."""
    if isinstance(goal, JointGoal):
        idx = joint_indices(akr, goal.joints)
        return float(np.max(np.abs(q[idx] - np.asarray(goal.values)))), 0.0
    T = akr.compiled.link_pose(q, goal.link)
    pos = float(np.linalg.norm(T[:3, 3] - goal.pose[:3, 3]))
    if goal.position_only:
        return pos, 0.0
    R = goal.pose[:3, :3].T @ T[:3, :3]
    ang = float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))
    return pos, ang


def goal_reached(akr, q: np.ndarray, goal: TaskGoal) -> bool:
    err, ang = goal_error(akr, q, goal)
    ang_tol = getattr(goal, "angle_tolerance", np.inf)
    return err <= goal.tolerance and ang <= ang_tol
