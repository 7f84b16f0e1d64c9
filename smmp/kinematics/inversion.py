"""Kinematics inversion (paper, Alg. 1): re-root a tree at any link.

Why it is needed: the AKR attaches the grasped link of an object to the gripper, so the
object's tree must hang from that link for the AKR to stay a tree.

What we guarantee (stronger than Alg. 1 needs, and what users rely on): the inverted tree
has the same links (plus geometry-less helper links, below) and the same joint names; for the same joint values, every link has the
same world pose as in the original tree when the new root is placed at its original pose.
Hence no sign flip: a reversed joint keeps its limits [lower, upper] and its value means
the same thing, its axis is negated instead.

How: link frames never move, so side-branch joints are kept unchanged (Alg. 1 re-bases them
because its link frames move; ours need no re-basing). A reversed joint from child ``c`` to
parent ``p`` must produce ``T_cp(q) = M(-q) O^-1`` (``O`` = original origin, ``M`` = motion
in ``c``). For fixed and prismatic joints, and revolute joints whose origin lies on their
own axis line, that is ``O^-1 @ motion(-R_O k, q)``: one joint. Otherwise the rotation axis
does not pass through ``p``'s origin, so a geometry-less link ``<joint>/frame`` (the joint
frame) is inserted: ``c --joint(axis -k)--> <joint>/frame --fixed <joint>/offset (O^-1)--> p``.
Inverting back removes these helper links again, so a double inversion restores the
original structure.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from smmp.errors import SmmpError
from smmp.kinematics.se3 import inv
from smmp.kinematics.tree import Joint, KinematicTree, Link, preorder

HELPER_LINK_SUFFIX = "/frame"
HELPER_JOINT_SUFFIX = "/offset"


def invert_tree(tree: KinematicTree, new_root: str) -> KinematicTree:
    """A copy of ``tree`` re-rooted at ``new_root`` (same link poses for the same joint values)."""
    if new_root not in tree.links:
        raise SmmpError(f"{tree.name}: link '{new_root}': no such link (links: {', '.join(tree.links)})")
    path = tree.path_from_root(new_root)
    on_path = {j.name for j in path}
    links = {n: Link(n, list(link.geometries)) for n, link in tree.links.items()}
    used = set(links) | set(tree.joints)
    reversed_joints: list[Joint] = []
    for j in reversed(path):  # from the new root upwards
        reversed_joints.extend(_reverse(j, links, used))
    joints = reversed_joints + [_copy(j) for j in tree.joints.values() if j.name not in on_path]
    joints = _drop_helpers(joints, links)
    out = KinematicTree(name=tree.name, root=new_root)
    for link in links.values():
        out.add_link(link)
    for j in preorder(joints, new_root):
        out.add_joint(j)
    return out


def _copy(j: Joint) -> Joint:
    return replace(j, origin=j.origin.copy(), axis=j.axis.copy())


def _unique(name: str, used: set[str]) -> str:
    out, i = name, 1
    while out in used:
        i += 1
        out = f"{name}{i}"
    used.add(out)
    return out


def _reverse(j: Joint, links: dict[str, Link], used: set[str]) -> list[Joint]:
    """Joints from ``j.child`` to ``j.parent`` giving the same relative pose for the same value."""
    O_inv = inv(j.origin)
    if j.type == "fixed":
        return [replace(j, parent=j.child, child=j.parent, origin=O_inv, axis=j.axis.copy())]
    R, t = j.origin[:3, :3], j.origin[:3, 3]
    axis_in_parent = R @ j.axis
    if j.type == "prismatic" or np.linalg.norm(np.cross(t, axis_in_parent)) < 1e-12:
        return [replace(j, parent=j.child, child=j.parent, origin=O_inv, axis=-axis_in_parent)]
    helper = _unique(j.name + HELPER_LINK_SUFFIX, used)
    links[helper] = Link(helper)
    moving = replace(j, parent=j.child, child=helper, origin=np.eye(4), axis=-j.axis)
    offset = Joint(_unique(j.name + HELPER_JOINT_SUFFIX, used), "fixed", helper, j.parent, origin=O_inv)
    return [moving, offset]


def _drop_helpers(joints: list[Joint], links: dict[str, Link]) -> list[Joint]:
    """Fold helper links left between a fixed parent joint and one child joint (double inversion)."""
    for name in [n for n in links if n.endswith(HELPER_LINK_SUFFIX) and not links[n].geometries]:
        parents = [j for j in joints if j.child == name]
        kids = [j for j in joints if j.parent == name]
        if len(parents) == 1 and len(kids) == 1 and parents[0].type == "fixed":
            p, k = parents[0], kids[0]
            merged = replace(k, parent=p.parent, origin=p.origin @ k.origin)
            joints = [merged if j is k else j for j in joints if j is not p]
            del links[name]
    return joints
