"""``pick_place``: carry a rigid box or cylinder from one table to another.

Both tables stand with their long side along x and the robot's side at -y; the object
stands upright near table A's robot-side edge and goes to a spot near table B's. Its goal
is a pose goal with the bottom face exactly on table B's top (0 gap), naming table B as its
``support`` (resting contact, docs/problem-format.md).
"""

from __future__ import annotations

import math

import numpy as np

from smmp.families import SceneDraft
from smmp_scenes.build import (BASE_HALF, ROBOT, Frame, arena_around, box_geom, cylinder_geom, link, mm, rad,
                               readme_table, robot_urdf, uniform)

PALM_CLEAR = 0.05  # top grasp: tcp this far below the top, so the palm (0.045 behind the tcp) stays clear


def _table(rng, x: float, y: float) -> tuple[dict, tuple[float, float, float]]:
    size = (uniform(rng, 0.8, 1.2), uniform(rng, 0.6, 0.8), uniform(rng, 0.4, 1.0))
    return Frame().box(size, (x, y, size[2] / 2)), size


def _spot(rng, box: dict, size) -> tuple[float, float]:
    """A point on the table top 0.15 m in from its ends and 0.1-0.2 m from the robot's edge."""
    x = uniform(rng, box["xyz"][0] - size[0] / 2 + 0.15, box["xyz"][0] + size[0] / 2 - 0.15)
    return x, mm(box["xyz"][1] - size[1] / 2 + uniform(rng, 0.1, 0.2))


def pick_place(rng: np.random.Generator) -> SceneDraft:
    shape = "box" if rng.random() < 0.5 else "cylinder"
    grasp = "top" if rng.random() < 0.5 else "side"
    height = uniform(rng, 0.10 if grasp == "top" else 0.12, 0.20)
    if shape == "box":
        dims = (uniform(rng, 0.04, 0.07), uniform(rng, 0.04, 0.07), height)
        geom = box_geom("body", dims, (0, 0, height / 2))
        size_text = f"{dims[0]:.3f} x {dims[1]:.3f} x {height:.3f} m"
    else:
        radius = uniform(rng, 0.02, 0.035)
        geom = cylinder_geom("body", radius, height, (0, 0, height / 2))
        size_text = f"radius {radius:.3f} m, {height:.3f} m tall"
    table_a, size_a = _table(rng, 0.0, 0.0)
    gap = uniform(rng, 1.2, 2.5)
    table_b, size_b = _table(rng, 0.0, 0.0)
    xb, yb = mm(size_a[0] / 2 + gap + size_b[0] / 2), uniform(rng, -0.5, 0.5)
    table_b = Frame().box(size_b, (xb, yb, size_b[2] / 2))
    start_xy, goal_xy = _spot(rng, table_a, size_a), _spot(rng, table_b, size_b)
    # side grasp: the object's +x points away from the robot (+y), the tcp approaches along it
    yaw_start = math.pi / 2 if grasp == "side" else uniform(rng, -math.pi, math.pi, 4)
    yaw_goal = math.pi / 2 if grasp == "side" else uniform(rng, -math.pi, math.pi, 4)
    if grasp == "top":  # approach down (tcp z = -z), fingers closing along the object's y
        g = {"link": "body", "xyz": [0.0, 0.0, mm(height - PALM_CLEAR)], "rpy": [rad(math.pi), 0.0, 0.0]}
    else:  # approach along the object's +x, fingers closing horizontally; palm bottom >= 6 cm above the table
        g = {"link": "body", "xyz": [0.0, 0.0, mm(max(0.09, 0.55 * height))], "rpy": [0.0, rad(math.pi / 2), 0.0]}
    urdf = robot_urdf(shape, f"Generated rigid {shape} ({size_text}). Frame `body`: the centre of its bottom face, "
                              "z up.", [link("body", [geom])])
    obj = {"kind": "rigid", "urdf": f"objects/{shape}.urdf", "root": "floating",
           **Frame().pose((start_xy[0], start_xy[1], size_a[2]), yaw_start),
           "grasps": {grasp: g},
           "goals": {"on_table_b": {"link": "body", **Frame().pose((goal_xy[0], goal_xy[1], size_b[2]), yaw_goal),
                                    "tolerance": 0.02, "angle_tolerance": 0.1, "support": "table_b"}}}
    obstacles = {"table_a": table_a, "table_b": table_b}
    arena = arena_around(list(obstacles.values()), 1.5)
    arena["y"][0] = min(arena["y"][0], -3.0)
    regions = {}
    for name, (x, _), table, size in (("reach", start_xy, table_a, size_a), ("final", goal_xy, table_b, size_b)):
        edge = table["xyz"][1] - size[1] / 2 - BASE_HALF[1] - 0.05
        r = Frame().region((x - 0.15, x + 0.15), (edge - 0.2, edge), 0.0, 0.2, arena)
        regions[name] = r if name == "reach" else {**r, "goal": "on_table_b"}
    obj["regions"] = regions
    mid = (xb - size_b[0] / 2 + size_a[0] / 2) / 2
    start = Frame().region((mid - 0.5, mid + 0.5), (-2.5, -2.0), 0.0, 0.5, arena)
    scene = {"description": f"Carry a {shape} ({size_text}) from table_a to table_b, grasped from the {grasp}",
             "robot": ROBOT, "arena": arena, "start": start, "obstacles": obstacles, "objects": {shape: obj}}
    pddl = (f"; Task layer of a generated scene in the AKR domain (domains/akr.pddl): carry the {shape} from\n"
            f"; table_a to table_b. Names match scene.toml: object {shape}, grasp "
            f"{grasp}, goal on_table_b\n; (on_table_a is the object's initial placement; it is not a motion goal).\n"
            f"(define (problem pick-place)\n  (:domain akr)\n  (:objects\n    robot - akr\n    {shape} - rigid\n"
            f"    {grasp} - grasp\n    on_table_a on_table_b - state)\n  (:init\n    (hand-empty robot)\n"
            f"    (grasp-of {grasp} {shape})\n    (in-state {shape} on_table_a)\n    (allowed {shape} on_table_b)\n"
            "    (placement on_table_a)\n    (placement on_table_b)\n    (occupied on_table_a)\n"
            f"    (reachable on_table_a)\n    (reachable on_table_b))\n  (:goal (in-state {shape} on_table_b)))\n")
    rows = [("object", f"{shape}, {size_text}", "box (sides U(0.04, 0.07)) or cylinder (radius U(0.02, 0.035)); "
                                                "height U(0.10, 0.20) (top grasp) or U(0.12, 0.20) (side)"),
            ("grasp", grasp, "top or side"),
            ("table_a", f"{size_a[0]:.3f} x {size_a[1]:.3f} m, {size_a[2]:.3f} m high", "U(0.8, 1.2) x U(0.6, 0.8), U(0.4, 1.0) high"),
            ("table_b", f"{size_b[0]:.3f} x {size_b[1]:.3f} m, {size_b[2]:.3f} m high at ({xb:.3f}, {yb:.3f})",
             "same; gap U(1.2, 2.5) m, y U(-0.5, 0.5)"),
            ("start on table_a", f"({start_xy[0]:.3f}, {start_xy[1]:.3f}), yaw {yaw_start:.4f}",
             "0.15 m in from the ends, 0.1-0.2 m from the robot's edge; yaw pi/2 (side) or U(-pi, pi) (top)"),
            ("goal on table_b", f"({goal_xy[0]:.3f}, {goal_xy[1]:.3f}), yaw {yaw_goal:.4f}, bottom on the top (0 gap)",
             "as the start")]
    return SceneDraft(scene, {f"objects/{shape}.urdf": urdf, "problem.pddl": pddl},
                      readme_table(f"A {shape} carried from table_a ({size_a[2]:.2f} m) to table_b "
                                   f"({size_b[2]:.2f} m), grasped from the {grasp}.", rows))
