"""Kinematic trees as plain data: the source of truth that compiled models are built from.

Conventions (as URDF): a joint's ``origin`` is the pose of the child link frame in the parent
link frame at joint value 0; the joint moves the child about/along ``axis`` expressed in
the child frame, so ``T_parent_child(q) = origin @ motion(axis, q)``. Poses are 4x4
homogeneous numpy arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

JOINT_TYPES = ("fixed", "revolute", "prismatic")


@dataclass(frozen=True)
class Box:
    size: tuple[float, float, float]


@dataclass(frozen=True)
class Cylinder:
    radius: float
    length: float  # along local z


@dataclass(frozen=True)
class Sphere:
    radius: float


@dataclass(frozen=True)
class Capsule:
    radius: float
    length: float  # length of the segment between the two hemisphere centres, along z


@dataclass(frozen=True)
class Mesh:
    path: Path
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


Shape = Box | Cylinder | Sphere | Capsule | Mesh


@dataclass
class Geometry:
    """A collision shape rigidly attached to a link, at ``origin`` in the link frame."""

    shape: Shape
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    name: str = ""


@dataclass
class Link:
    name: str
    geometries: list[Geometry] = field(default_factory=list)


@dataclass
class Joint:
    name: str
    type: str  # one of JOINT_TYPES
    parent: str
    child: str
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    lower: float = -np.inf
    upper: float = np.inf
    velocity: float = np.inf


@dataclass
class KinematicTree:
    """Links and joints forming a tree rooted at ``root``; joints keep insertion order."""

    name: str
    root: str
    links: dict[str, Link] = field(default_factory=dict)
    joints: dict[str, Joint] = field(default_factory=dict)

    def add_link(self, link: Link) -> Link:
        self.links[link.name] = link
        return link

    def add_joint(self, joint: Joint) -> Joint:
        self.joints[joint.name] = joint
        return joint

    def parent_joint(self, link: str) -> Joint | None:
        for j in self.joints.values():
            if j.child == link:
                return j
        return None

    def child_joints(self, link: str) -> list[Joint]:
        return [j for j in self.joints.values() if j.parent == link]

    def path_from_root(self, link: str) -> list[Joint]:
        """Joints from the root down to ``link``."""
        path = []
        j = self.parent_joint(link)
        while j is not None:
            path.append(j)
            j = self.parent_joint(j.parent)
        return path[::-1]

    def moving_joints(self) -> list[Joint]:
        return [j for j in self.joints.values() if j.type != "fixed"]


def preorder(joints: list[Joint], root: str) -> list[Joint]:
    """Depth-first, parent-first order of ``joints`` from link ``root``; at each link the
    children keep list order (so a tree's joints can be added to a builder in order)."""
    children: dict[str, list[Joint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    out, stack = [], list(reversed(children.get(root, [])))
    while stack:
        j = stack.pop()
        out.append(j)
        stack.extend(reversed(children.get(j.child, [])))
    return out
