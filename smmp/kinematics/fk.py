"""Pure-numpy forward kinematics of a :class:`KinematicTree`.

Independent of pinocchio on purpose: it is the ground truth the compiled model, the
inversion and the AKR are tested against, and it places static objects in a scene.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from smmp.kinematics.se3 import axis_angle, inv, joint_motion, rpy_to_matrix, transform, translation  # noqa: F401
from smmp.kinematics.tree import Joint, KinematicTree


def joint_transform(joint: Joint, value: float = 0.0) -> np.ndarray:
    """Pose of the child link frame in the parent link frame: ``origin @ motion(value)``."""
    if joint.type == "fixed":
        return joint.origin
    return joint.origin @ joint_motion(joint.type, joint.axis, value)


def forward_kinematics(tree: KinematicTree, q: Mapping[str, float] | None = None,
                       root_pose: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """World pose (4x4) of every link; joints absent from ``q`` are at 0."""
    q = q or {}
    children: dict[str, list[Joint]] = {}
    for j in tree.joints.values():
        children.setdefault(j.parent, []).append(j)
    poses = {tree.root: np.eye(4) if root_pose is None else np.asarray(root_pose, dtype=float)}
    stack = [tree.root]
    while stack:
        link = stack.pop()
        for j in children.get(link, ()):
            poses[j.child] = poses[link] @ joint_transform(j, float(q.get(j.name, 0.0)))
            stack.append(j.child)
    return poses
