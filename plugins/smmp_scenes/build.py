"""What every family needs to write a scene: URDF text, boxes, handles, grasps, regions,
the PDDL task and the README table. One place, so the families only hold their geometry.

Conventions: metres and radians; numbers are rounded to the millimetre (angles to 1e-4 rad)
when sampled, so that the README, scene.toml and URDFs show the same values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smmp.kinematics.se3 import matrix_to_rpy

ROBOT = "mobile_ur5e"
WALL_THICKNESS = 0.1
BASE_HALF = (0.495, 0.335)  # the mobile UR5e's base box half-extents (docs/problem-format.md)


def mm(x: float) -> float:
    return round(float(x), 3)


def rad(x: float) -> float:
    return round(float(x), 4)


def uniform(rng: np.random.Generator, lo: float, hi: float, digits: int = 3) -> float:
    return round(float(rng.uniform(lo, hi)), digits)


def wrap_half_turn(yaw: float) -> float:
    """``yaw`` shifted by whole half turns into (-pi/2, pi/2]: the base box is symmetric under
    a half turn and the arm turns on its pan joint, so a base-pose region means the same."""
    return yaw - math.pi * math.ceil((yaw - math.pi / 2) / math.pi)


# -- planar frames ------------------------------------------------------------------------

@dataclass(frozen=True)
class Frame:
    """A floor frame (x, y, yaw) mapping a family's canonical layout into the world."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    def point(self, px: float, py: float) -> tuple[float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + c * px - s * py, self.y + s * px + c * py

    def point3(self, p) -> np.ndarray:
        return np.array([*self.point(p[0], p[1]), p[2]])

    def direction(self, dx: float, dy: float) -> tuple[float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return c * dx - s * dy, s * dx + c * dy

    def box(self, size, centre) -> dict:
        """A static box obstacle: ``size`` and ``centre`` (x, y, z) in this frame."""
        x, y = self.point(centre[0], centre[1])
        out = {"shape": "box", "size": [mm(s) for s in size], "xyz": [mm(x), mm(y), mm(centre[2])]}
        if abs(math.remainder(self.yaw, 2 * math.pi)) > 1e-9:
            out["rpy"] = [0.0, 0.0, rad(self.yaw)]
        return out

    def pose(self, xyz, yaw: float = 0.0) -> dict:
        x, y = self.point(xyz[0], xyz[1])
        return {"xyz": [mm(x), mm(y), mm(xyz[2])], "rpy": [0.0, 0.0, rad(math.remainder(self.yaw + yaw, 2 * math.pi))]}

    def region(self, xr, yr, yaw_c: float, yaw_half: float, arena=None) -> dict:
        """An axis-aligned base-pose region from an interval box in this frame (exact for
        frames turned by a multiple of pi/2: the corners' bounding box), clipped to ``arena``."""
        pts = np.array([self.point(x, y) for x in xr for y in yr])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        if arena is not None:
            lo = np.maximum(lo, [arena["x"][0] + 0.5, arena["y"][0] + 0.5])
            hi = np.maximum(np.minimum(hi, [arena["x"][1] - 0.5, arena["y"][1] - 0.5]), lo)
        c = wrap_half_turn(self.yaw + yaw_c)
        return {"x": [mm(lo[0]), mm(hi[0])], "y": [mm(lo[1]), mm(hi[1])], "yaw": [rad(c - yaw_half), rad(c + yaw_half)]}


def arena_around(boxes: list[dict], margin: float) -> dict:
    """The smallest axis-aligned floor area holding every box obstacle's footprint, plus ``margin``."""
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for b in boxes:
        yaw = b.get("rpy", [0, 0, 0])[2]
        c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
        half = np.array([c * b["size"][0] + s * b["size"][1], s * b["size"][0] + c * b["size"][1]]) / 2
        lo, hi = np.minimum(lo, np.array(b["xyz"][:2]) - half), np.maximum(hi, np.array(b["xyz"][:2]) + half)
    return {"x": [mm(lo[0] - margin), mm(hi[0] + margin)], "y": [mm(lo[1] - margin), mm(hi[1] + margin)]}


# -- URDF ---------------------------------------------------------------------------------

def _v(xs) -> str:
    return " ".join(f"{x:g}" for x in (round(float(v), 7) for v in xs))


def box_geom(name: str, size, xyz, rpy=(0.0, 0.0, 0.0)) -> str:
    return (f'    <collision name="{name}">\n      <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n'
            f'      <geometry><box size="{_v(size)}"/></geometry>\n    </collision>')


def cylinder_geom(name: str, radius: float, length: float, xyz, rpy=(0.0, 0.0, 0.0)) -> str:
    return (f'    <collision name="{name}">\n      <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n'
            f'      <geometry><cylinder radius="{radius:g}" length="{length:g}"/></geometry>\n    </collision>')


def link(name: str, geoms: list[str] = ()) -> str:
    if not geoms:
        return f'  <link name="{name}"/>'
    return f'  <link name="{name}">\n' + "\n".join(geoms) + "\n  </link>"


def joint(name: str, kind: str, parent: str, child: str, xyz=(0, 0, 0), axis=None, limits=None,
          velocity: float = 1.0) -> str:
    out = [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
           f'    <origin xyz="{_v(xyz)}" rpy="0 0 0"/>']
    if axis is not None:
        out.append(f'    <axis xyz="{_v(axis)}"/>')
    if limits is not None:
        out.append(f'    <limit lower="{limits[0]:g}" upper="{limits[1]:g}" velocity="{velocity:g}" effort="100"/>')
    return "\n".join(out + ["  </joint>"])


def robot_urdf(name: str, comment: str, parts: list[str]) -> str:
    return ('<?xml version="1.0"?>\n<!-- ' + comment.strip() + " -->\n" + f'<robot name="{name}">\n'
            + "\n\n".join(parts) + "\n</robot>\n")


# -- handles and grasps -------------------------------------------------------------------

def grasp_rpy(approach, close) -> list[float]:
    """rpy of the tcp frame whose z (approach) and y (finger closing) axes are given."""
    z, y = np.asarray(approach, float), np.asarray(close, float)
    R = np.column_stack([np.cross(y, z), y, z])
    return [rad(v) for v in matrix_to_rpy(R)]


def bar_handle(centre, face_x: float, out: int, axis: str, length: float, radius: float) -> tuple[list[str], list[str]]:
    """A round bar ``length`` long along ``axis`` ("y" horizontal, "z" vertical) with its
    centre at ``centre`` (parent-link frame), in front of the face at x = ``face_x`` on the
    side ``out`` (+1/-1), on two 15 mm stand-offs ending 2 mm short of the bar.
    Returns (stand-off geometries for the parent link, bar geometry in the handle frame)."""
    gap = abs(centre[0] - face_x) - radius - 0.002
    post_x = face_x + out * gap / 2
    k = 1 if axis == "y" else 2
    posts = []
    for i, side in enumerate((1, -1)):
        p = [post_x, centre[1], centre[2]]
        p[k] += side * (length / 2 - 0.02)
        posts.append(box_geom(f"post_{i}", (gap, 0.015, 0.015), p))
    rpy = (math.pi / 2, 0.0, 0.0) if axis == "y" else (0.0, 0.0, 0.0)
    return posts, [cylinder_geom("bar", radius, length, (0, 0, 0), rpy)]


# -- PDDL and README ----------------------------------------------------------------------

def open_task_pddl(task: str, obj: str, grasp: str, goal: str, what: str) -> str:
    """The AKR task of opening an articulated object (as the shipped door and drawer)."""
    return (f"; Task layer of a generated scene in the AKR domain (domains/akr.pddl): {what}.\n"
            f"; Names match scene.toml: object {obj}, grasp {grasp}, goal {goal} (closed is the initial\n"
            "; state; it is not a motion goal).\n"
            f"(define (problem {task})\n  (:domain akr)\n  (:objects\n    robot - akr\n    {obj} - articulated\n"
            f"    {grasp} - grasp\n    closed {goal} - state)\n  (:init\n    (hand-empty robot)\n"
            f"    (grasp-of {grasp} {obj})\n    (in-state {obj} closed)\n    (allowed {obj} {goal})\n"
            f"    (reachable closed)\n    (reachable {goal}))\n  (:goal (in-state {obj} {goal})))\n")


def readme_table(title: str, rows: list[tuple[str, object, str]]) -> str:
    """The README body: what the scene is and a table of its sampled numbers."""
    lines = [title, "", "| parameter | value | sampled from |", "|---|---|---|"]
    for name, value, how in rows:
        lines.append(f"| {name} | {value} | {how} |")
    return "\n".join(lines)
