"""Test helpers: exact distances between tree geometries with coal (ground truth for tests).

Kept in tests on purpose: the planner's collision model is the compiled pinocchio/coal model;
these helpers only check that shipped models and scenes are geometrically consistent.
"""

from __future__ import annotations

import itertools

import coal
import numpy as np

from smmp.kinematics.tree import Box, Capsule, Cylinder, Geometry, KinematicTree, Sphere


def coal_shape(shape):
    if isinstance(shape, Box):
        return coal.Box(*shape.size)
    if isinstance(shape, Capsule):
        return coal.Capsule(shape.radius, shape.length)
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius, shape.length)
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius)
    raise TypeError(f"no coal shape for {shape!r}")


def distance(shape_a, pose_a: np.ndarray, shape_b, pose_b: np.ndarray) -> float:
    """Signed distance between two shapes at world poses (negative = penetration depth)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    ta = coal.Transform3s(pose_a[:3, :3], pose_a[:3, 3])
    tb = coal.Transform3s(pose_b[:3, :3], pose_b[:3, 3])
    coal.distance(coal_shape(shape_a), ta, coal_shape(shape_b), tb, req, res)
    return float(res.min_distance)


def bodies(tree: KinematicTree) -> dict[str, str]:
    """Map link -> body id: links joined by fixed joints form one rigid body."""
    body = {tree.root: tree.root}
    for j in tree.joints.values():  # parent-first order
        body[j.child] = body[j.parent] if j.type == "fixed" else j.child
    return body


def non_adjacent_pairs(tree: KinematicTree) -> list[tuple[str, str]]:
    """Pairs of links on different rigid bodies not connected by one moving joint."""
    body = bodies(tree)
    adjacent = {frozenset((body[j.parent], body[j.child])) for j in tree.joints.values() if j.type != "fixed"}
    links = [n for n, l in tree.links.items() if l.geometries]
    out = []
    for a, b in itertools.combinations(links, 2):
        if body[a] == body[b] or frozenset((body[a], body[b])) in adjacent:
            continue
        out.append((a, b))
    return out


def world_geometries(tree: KinematicTree, poses: dict[str, np.ndarray]) -> list[tuple[str, Geometry, np.ndarray]]:
    return [(n, g, poses[n] @ g.origin) for n, l in tree.links.items() for g in l.geometries]


def min_self_distance(tree: KinematicTree, poses: dict[str, np.ndarray]) -> tuple[float, tuple]:
    best = (np.inf, None)
    for a, b in non_adjacent_pairs(tree):
        for ga in tree.links[a].geometries:
            for gb in tree.links[b].geometries:
                d = distance(ga.shape, poses[a] @ ga.origin, gb.shape, poses[b] @ gb.origin)
                if d < best[0]:
                    best = (d, (a, ga.name, b, gb.name))
    return best


def object_clearance(problem, name: str, joints: dict | None = None) -> tuple[float, str]:
    """Smallest signed distance between object ``name`` (its initial joint values overridden
    by ``joints``) and the scene's static obstacles, with the obstacle's name."""
    obj = problem.object(name)
    poses = obj.link_poses(joints)
    best = (np.inf, "")
    for link, geom, pose in world_geometries(obj.tree, poses):
        for ob in problem.scene.obstacles.values():
            d = distance(geom.shape, pose, ob.shape, ob.pose)
            best = min(best, (d, ob.name))
    return best


def tcp_height_bound(robot) -> float:
    """Highest the robot's tcp can be for any joint values: the first moving joint's
    height plus the lengths of every link offset after it (triangle inequality)."""
    path = robot.tree.path_from_root(robot.ee_link)
    first = next(i for i, j in enumerate(path) if j.type != "fixed")
    z0 = robot.base_height + sum(j.origin[2, 3] for j in path[: first + 1])
    return float(z0 + sum(np.linalg.norm(j.origin[:3, 3]) for j in path[first + 1:]))
