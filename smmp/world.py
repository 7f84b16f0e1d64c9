"""The world between actions: robot configuration, object states, what the gripper holds.

Actions change the world (``pick-akr`` attaches an object, ``place-akr`` moves it and
detaches it); everything a planner needs to see as an obstacle is derived from here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from smmp import angles
from smmp.errors import SmmpError
from smmp.kinematics.fk import forward_kinematics
from smmp.kinematics.tree import Box, Cylinder, Sphere, Capsule

@dataclass(frozen=True)
class Held:
    """An object attached to the end effector: grasped ``link`` at ``attach`` (ee -> link)."""

    object: str
    grasp: str
    link: str
    attach: np.ndarray


@dataclass(frozen=True)
class Release:
    """What the last ``place-akr`` let go of: ``link`` of ``object``, by the gripper or by
    the tip of ``tool``. The next action starts with the hand (or the tip) at it."""

    object: str
    link: str
    tool: str | None = None


@dataclass
class WorldState:
    """The world between two actions. ``held`` is the object in the gripper; when it is a
    tool, ``held_by_tip`` is the object its tip is attached to (``attach``: that object's
    link in the end-effector frame, as for ``held``). A held object's entry in
    ``object_poses`` follows the hand (``smmp.actions.apply_action``); ``released`` is
    what the last action let go of, if it was a place."""

    robot: dict[str, float]  # virtual base and arm joint values by name
    object_joints: dict[str, dict[str, float]]
    object_poses: dict[str, np.ndarray]  # world pose of each object's root link
    held: Held | None = None
    held_by_tip: Held | None = None
    released: Release | None = None

    def copy(self) -> "WorldState":
        return WorldState(dict(self.robot), {k: dict(v) for k, v in self.object_joints.items()},
                          {k: v.copy() for k, v in self.object_poses.items()}, self.held, self.held_by_tip,
                          self.released)

    def carried(self) -> tuple[str, ...]:
        """Names of the objects attached to the robot (gripper, then tool tip)."""
        return tuple(h.object for h in (self.held, self.held_by_tip) if h is not None)

    def with_robot(self, values: dict[str, float]) -> "WorldState":
        w = self.copy()
        w.robot.update(values)
        return w


FLOOR_POSE_JOINTS = ("base_x", "base_y", "base_yaw")  # the base joints a floor pose (x, y, yaw) sets


def base_pose_values(pose: tuple[float, float, float]) -> dict[str, float]:
    """Virtual base joint values of a floor pose (x, y, yaw), the yaw wrapped into the yaw
    joint's (−π, π]; any other base joint stays 0."""
    x, y, yaw = (float(v) for v in pose)
    return dict(zip(FLOOR_POSE_JOINTS, (x, y, angles.wrap(yaw))))


def floor_pose(values) -> np.ndarray:
    """The floor pose (x, y, yaw) of virtual base joint values (missing ones are 0)."""
    return np.array([float(values.get(name, 0.0)) for name in FLOOR_POSE_JOINTS])


def initial_world(problem, base_pose: tuple[float, float, float]) -> WorldState:
    robot = problem.robot
    values = {**base_pose_values(base_pose), **robot.home}
    return WorldState(
        robot=values,
        object_joints={n: dict(o.joints) for n, o in problem.scene.objects.items()},
        object_poses={n: o.pose.copy() for n, o in problem.scene.objects.items()},
    )


def object_link_poses(problem, world: WorldState, name: str) -> dict[str, np.ndarray]:
    obj = problem.scene.objects[name]
    return forward_kinematics(obj.tree, world.object_joints[name], world.object_poses[name])


def static_geometry(problem, world: WorldState, exclude: tuple[str, ...] = ()) -> list[tuple]:
    """Obstacles plus every object not in ``exclude``, as ``(name, shape, world pose)``.

    Object geometries are named ``object/link/index`` so that pairs can be disabled by
    object link (e.g. the gripper touching the handle it grasps).
    """
    out = [(o.name, o.shape, o.pose) for o in problem.scene.obstacles.values()]
    for name, obj in problem.scene.objects.items():
        if name in exclude:
            continue
        poses = object_link_poses(problem, world, name)
        for link_name, link in obj.tree.links.items():
            for i, g in enumerate(link.geometries):
                out.append((f"{name}/{link_name}/{i}", g.shape, poses[link_name] @ g.origin))
    return out


def footprint_obstacles(static: list[tuple], max_height: float, min_height: float = -np.inf):
    """2-D footprints (for the base occupancy grid) of shapes reaching below ``max_height``
    and above ``min_height`` (the heights at which they stand in the base's way)."""
    from smmp.basegrid import Box2D, Disc2D

    out = []
    for _name, shape, pose in static:
        R, p = pose[:3, :3], pose[:3, 3]
        half = half_extents(shape)
        # world-axis half extents of the rotated box bounding the shape
        aabb = np.abs(R) @ half
        if p[2] - aabb[2] > max_height or p[2] + aabb[2] < min_height:
            continue
        if isinstance(shape, Box) and abs(R[2, 2]) > 1.0 - 1e-9:
            yaw = float(np.arctan2(R[1, 0], R[0, 0]))
            out.append(Box2D((p[0], p[1]), (half[0], half[1]), yaw))
        elif isinstance(shape, (Sphere,)) or (isinstance(shape, (Cylinder, Capsule)) and abs(R[2, 2]) > 1.0 - 1e-9):
            out.append(Disc2D((p[0], p[1]), float(half[0])))
        else:
            out.append(Box2D((p[0], p[1]), (aabb[0], aabb[1]), 0.0))
    return out


def half_extents(shape) -> np.ndarray:
    if isinstance(shape, Box):
        return np.asarray(shape.size, dtype=float) / 2
    if isinstance(shape, Sphere):
        return np.full(3, shape.radius)
    if isinstance(shape, Cylinder):
        return np.array([shape.radius, shape.radius, shape.length / 2])
    if isinstance(shape, Capsule):
        return np.array([shape.radius, shape.radius, shape.length / 2 + shape.radius])
    raise SmmpError(f"shape {type(shape).__name__} has no footprint (meshes are not static obstacles)")

