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
    R, J, _ = task_terms_many(akr, np.asarray(q, dtype=float).reshape(1, -1), goal)
    return R[0], J[0]


def task_terms_many(akr, Q: np.ndarray, goal: TaskGoal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`task_residual` at every row of ``Q`` (m, nq), and :func:`goal_error` there:
    ``(R (m, k), J (m, k, nq), errors (m, 2))``, from one kinematics pass a row.

    IK asks for all three at every iteration of every seed in flight; computed apart, the
    link's pose came from three passes (its residual, its Jacobian, the goal test) and the
    goal test from a Python loop: 12 µs a row for the residual and 19 µs for the test on
    the drawer's arm, against 7.5 µs and a fraction of a microsecond here."""
    m = len(Q)
    if isinstance(goal, JointGoal):
        idx, J = _joint_rows(akr, goal.joints)
        return Q[:, idx] - np.asarray(goal.values), np.broadcast_to(J, (m, *J.shape)), _errors(akr, goal, Q, None)
    c = akr.compiled
    model, data, fid = c.model, c.data, c.frame_id(goal.link)
    k = 3 if goal.position_only else 6
    R, J, T = np.empty((m, k)), np.empty((m, k, c.nq)), np.empty((m, 4, 4))
    inverse = pin.SE3(goal.pose).inverse()
    for i, q in enumerate(Q):
        pin.computeJointJacobians(model, data, q)  # forward kinematics too
        oMf = pin.updateFramePlacement(model, data, fid)
        T[i] = oMf.homogeneous
        if goal.position_only:
            R[i] = T[i, :3, 3] - goal.pose[:3, 3]
            J[i] = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED).reshape(6, model.nv)[:3]
        else:
            M = inverse * oMf
            R[i] = pin.log6(M).vector
            J[i] = pin.Jlog6(M) @ pin.getFrameJacobian(model, data, fid, pin.LOCAL).reshape(6, model.nv)
    return R, J, _errors(akr, goal, Q, T)


def _errors(akr, goal: TaskGoal, Q: np.ndarray, T: np.ndarray | None) -> np.ndarray:
    """(m, 2): :func:`goal_error` at the rows of ``Q`` whose link poses are ``T`` (m, 4, 4)
    (not needed for joint goals). The one place a goal's errors are computed."""
    if isinstance(goal, JointGoal):
        idx = joint_indices(akr, goal.joints)
        return np.stack([np.max(np.abs(Q[:, idx] - np.asarray(goal.values)), axis=1), np.zeros(len(Q))], axis=1)
    pos = np.linalg.norm(T[:, :3, 3] - goal.pose[:3, 3], axis=1)
    if goal.position_only:
        return np.stack([pos, np.zeros(len(T))], axis=1)
    trace = np.einsum("ij,mij->m", goal.pose[:3, :3], T[:, :3, :3])  # trace(R_goal^T R)
    return np.stack([pos, np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))], axis=1)


def goal_error(akr, q: np.ndarray, goal: TaskGoal) -> tuple[float, float]:
    """(position-or-joint error, angular error) in the goal's own units."""
    q = np.asarray(q, dtype=float).reshape(1, -1)
    T = None if isinstance(goal, JointGoal) else akr.compiled.link_pose(q[0], goal.link)[None]
    err, ang = _errors(akr, goal, q, T)[0]
    return float(err), float(ang)


def within_tolerance(goal: TaskGoal, errors: np.ndarray) -> np.ndarray:
    """(m,) bool: the goal is reached at the rows whose :func:`goal_error` are ``errors`` (m, 2)."""
    return (errors[:, 0] <= goal.tolerance) & (errors[:, 1] <= getattr(goal, "angle_tolerance", np.inf))


def goal_reached(akr, q: np.ndarray, goal: TaskGoal) -> bool:
    return bool(within_tolerance(goal, np.array([goal_error(akr, q, goal)]))[0])
