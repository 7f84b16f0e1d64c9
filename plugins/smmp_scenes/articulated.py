"""Articulated-object families: ``door``, ``cabinet_door`` (hinged panels) and ``drawer``.

Every scene is built in a canonical frame where the robot's side is +x or -x of a wall or a
cabinet front, then placed in the world with a :class:`~smmp_scenes.build.Frame`. The task is
always the shipped door's and drawer's: ``pick-akr OBJ handle``, ``place-akr OBJ opened``.
"""

from __future__ import annotations

import math

import numpy as np

from smmp.families import SceneDraft
from smmp_scenes.build import (ROBOT, WALL_THICKNESS, Frame, arena_around, bar_handle, box_geom,
                               grasp_rpy, joint, link, mm, open_task_pddl, rad, readme_table, robot_urdf, uniform)

PANEL_AXIS_GAP = 0.005  # hinge axis this far beside the panel's back face (as the shipped door)
STANDOFF = 0.055  # handle bar centre in front of the panel face (as the shipped door)


def hinged_panel(name: str, width: float, height: float, thickness: float, z0: float, hinge_gap: float,
                 side: int, face: int, handle_axis: str, handle_z: float, handle_from_edge: float,
                 handle_length: float, handle_radius: float, upper: float, comment: str) -> tuple[str, list, list]:
    """URDF of a panel on a vertical hinge. Frame ``base``: the hinge line at the floor; +x is
    where the panel swings to (positive angles open it, for either hand: the axis is +z or -z);
    the closed panel lies in x in [-thickness - gap, -gap] and runs from the hinge along
    ``side`` * y (``side`` = -1 or +1), starting ``hinge_gap`` from the hinge. The handle is on
    the face ``face`` (-1: the -x face, +1: the +x face), ``handle_from_edge`` from the free
    edge. Returns (URDF text, handle centre in ``base``, grasp rpy)."""
    g = PANEL_AXIS_GAP
    y0, y1 = side * hinge_gap, side * (hinge_gap + width)
    face_x = -g - thickness if face < 0 else -g
    hc = [face_x + face * STANDOFF, y1 - side * handle_from_edge, handle_z]
    posts, bar = bar_handle(hc, face_x, face, handle_axis, handle_length, handle_radius)
    panel = box_geom("panel", (thickness, width, height), (-g - thickness / 2, (y0 + y1) / 2, z0 + height / 2))
    approach = (-face, 0.0, 0.0)
    close = (0.0, 0.0, 1.0) if handle_axis == "y" else (0.0, 1.0, 0.0)
    urdf = robot_urdf(name, comment, [
        link("base"),
        joint("hinge", "revolute", "base", "panel", axis=(0, 0, -side), limits=(-0.01, rad(upper))),
        link("panel", [panel, *posts]),
        joint("handle_mount", "fixed", "panel", "handle", xyz=hc),
        link("handle", bar),
    ])
    return urdf, hc, grasp_rpy(approach, close)


def _swung(point, side: int, angle: float) -> np.ndarray:
    """Where a point of the panel (hinge frame) is when the door is open by ``angle``."""
    a = -side * angle  # rotation about +z (the axis is -side * z)
    c, s = math.cos(a), math.sin(a)
    return np.array([c * point[0] - s * point[1], s * point[0] + c * point[1], point[2]])


def _task(name: str, kind: str, hinge: Frame, pose_yaw: float, urdf_path: str, grasp_rpy_, goal_joints: dict,
          tolerance: float, regions: dict) -> dict:
    pose = hinge.pose((0.0, 0.0, 0.0), pose_yaw)
    return {"kind": kind, "urdf": urdf_path, "root": "fixed", **pose, "joints": {k: 0.0 for k in goal_joints},
            "grasps": {"handle": {"link": "handle", "xyz": [0.0, 0.0, 0.0], "rpy": grasp_rpy_}},
            "goals": {"opened": {"joints": goal_joints, "tolerance": tolerance}},
            "regions": regions}


def _reach_regions(world: Frame, handle_local, approach_local, open_local, open_approach, arena) -> dict:
    """The baselines' base-pose regions (docs/baselines.md), from the geometry: ``reach``
    0.55-0.75 m behind the handle along the approach, ``final`` 0.55-0.75 m behind the
    handle of the opened object; base turned along the approach; clipped to the arena."""
    out = {}
    for name, h, a in (("reach", handle_local, approach_local), ("final", open_local, open_approach)):
        a = np.asarray(a[:2], float) / np.linalg.norm(a[:2])
        c = np.asarray(h[:2]) - 0.65 * a
        r = world.region((c[0] - 0.1, c[0] + 0.1), (c[1] - 0.1, c[1] + 0.1), math.atan2(a[1], a[0]), 0.2, arena)
        out[name] = r if name == "reach" else {**r, "goal": "opened"}
    return out


def _start(world: Frame, xr, yr, arena) -> dict:
    return world.region(xr, yr, 0.0, 0.5, arena)


# -- door ---------------------------------------------------------------------------------

DOOR_HEIGHT = 2.04
WALL_HEIGHT = 2.06


def door(rng: np.random.Generator) -> SceneDraft:
    """A door in a wall at x = 0; the robot starts on the -x side (corridor or open floor)."""
    width = uniform(rng, 0.7, 1.2)
    hinge_side = "left" if rng.random() < 0.5 else "right"
    mode = "push" if rng.random() < 0.5 else "pull"
    handle_h = uniform(rng, 0.8, 1.2)
    layout = "corridor" if rng.random() < 0.5 else "open"
    goal = uniform(rng, 1.0, 1.6, 4)
    opening = width + 0.02
    if layout == "corridor":
        cw = uniform(rng, max(1.6, width + 0.4), 2.6)
        lim = cw / 2 - 0.1 - opening / 2
        y_door = uniform(rng, -lim, lim)
    else:
        cw, y_door = None, 0.0
    left = hinge_side == "left"  # as seen from the robot, which looks along +x: left is +y
    hinge_y = y_door + opening / 2 if left else y_door - opening / 2
    # hinge frame: +x is where the panel swings to; the panel runs from the hinge into the opening
    hinge = Frame(0.0, hinge_y, 0.0 if mode == "push" else math.pi)
    side = (-1 if left else 1) * (1 if mode == "push" else -1)
    face = -1 if mode == "push" else 1  # the robot's side of the panel, in the hinge frame
    urdf, hc, rpy = hinged_panel(
        "door", width, DOOR_HEIGHT, 0.04, 0.01, 0.01, side, face, "y", handle_h, 0.09, 0.10, 0.013, goal + 0.1,
        f"Generated door ({width:.3f} m, hinge {hinge_side}, {mode}). Frame `base`: the hinge line at the floor; "
        "x points where the panel swings; positive hinge angles open it.")

    half_y, x_far = 3.5, 2.5
    lo, hi = y_door - opening / 2, y_door + opening / 2
    obstacles = {
        "wall_left": Frame().box((WALL_THICKNESS, half_y - hi, WALL_HEIGHT), (0.0, (hi + half_y) / 2, WALL_HEIGHT / 2)),
        "wall_right": Frame().box((WALL_THICKNESS, lo + half_y, WALL_HEIGHT), (0.0, (lo - half_y) / 2, WALL_HEIGHT / 2)),
    }
    if layout == "corridor":
        for name, sgn in (("corridor_left", 1), ("corridor_right", -1)):
            obstacles[name] = Frame().box((4.5, WALL_THICKNESS, WALL_HEIGHT),
                                          (-2.25 - WALL_THICKNESS / 2, sgn * (cw / 2 + WALL_THICKNESS / 2), WALL_HEIGHT / 2))
    arena = {"x": [-5.0, x_far], "y": [-half_y, half_y]}
    ys = (-cw / 2 + 0.6, cw / 2 - 0.6) if cw else (-1.5, 1.5)
    start = _start(Frame(), (-3.8, -2.8), ys, arena)

    approach = np.array([*hinge.direction(-face, 0.0), 0.0])
    opened = _swung(hc, side, goal)
    a_open = _swung((-face, 0.0, 0.0), side, goal)
    regions = _reach_regions(Frame(), hinge.point3(hc), approach, hinge.point3(opened),
                             [*hinge.direction(a_open[0], a_open[1]), 0.0], arena)
    scene = {"description": f"{mode.capitalize()} open a {width:.2f} m door hinged on the {hinge_side} "
                            f"({layout}) to {goal:.2f} rad",
             "robot": ROBOT, "arena": arena, "start": start, "obstacles": obstacles,
             "objects": {"door": _task("door", "articulated", hinge, 0.0, "objects/door.urdf", rpy,
                                       {"hinge": goal}, 0.05, regions)}}
    rows = [("width (panel)", f"{width:.3f} m", "U(0.7, 1.2)"), ("hinge", hinge_side, "left or right (seen from the robot)"),
            ("opens by", mode, "push or pull"), ("handle height", f"{handle_h:.3f} m", "U(0.8, 1.2)"),
            ("layout", layout, "corridor or open wall"), ("goal angle", f"{goal:.4f} rad", "U(1.0, 1.6)")]
    if cw:
        rows += [("corridor width", f"{cw:.3f} m", "U(max(1.6, width + 0.4), 2.6)"),
                 ("door centre y", f"{y_door:.3f} m", "wall segments >= 0.1 m beside the opening")]
    return SceneDraft(scene, {"objects/door.urdf": urdf, "problem.pddl": open_task_pddl(
        "door", "door", "handle", "opened", f"{mode} the door open")},
        readme_table(f"A {width:.2f} m door in a wall at x = 0, hinged on the robot's {hinge_side}, opened by "
                     f"{mode}ing to {goal:.2f} rad; the robot starts on the -x side ({layout}).", rows))


# -- cabinet door -------------------------------------------------------------------------

def cabinet_door(rng: np.random.Generator) -> SceneDraft:
    """A wall-hung cabinet on the wall x = 0 (robot side +x) with a door opening towards the robot."""
    width = uniform(rng, 0.3, 0.7)
    hinge_side = "left" if rng.random() < 0.5 else "right"
    handle_h = uniform(rng, 0.8, 1.5)
    body_h = uniform(rng, 0.4, 0.8)
    depth = uniform(rng, 0.3, 0.4)
    bottom = uniform(rng, max(0.3, handle_h - body_h + 0.08), handle_h - 0.08)
    goal = uniform(rng, 1.0, 1.6, 4)
    wall_h = 2.4
    # robot looks along -x at the wall: its left is -y
    left = hinge_side == "left"
    hinge = Frame(depth + 0.035, -width / 2 if left else width / 2, 0.0)
    side = 1 if left else -1
    urdf, hc, rpy = hinged_panel(
        "cabinet_door", width - 0.01, body_h - 0.01, 0.02, bottom + 0.005, 0.005, side, 1, "z", handle_h, 0.045,
        0.12, 0.01, goal + 0.1,
        f"Generated cabinet door ({width:.3f} m, hinge {hinge_side}). Frame `base`: the hinge line at the floor; "
        "x points away from the wall; positive hinge angles open it.")
    obstacles = {
        "wall": Frame().box((WALL_THICKNESS, 6.0, wall_h), (-WALL_THICKNESS / 2, 0.0, wall_h / 2)),
        "cabinet": Frame().box((depth, width, body_h), (depth / 2, 0.0, bottom + body_h / 2)),
    }
    arena = {"x": [-0.2, 4.0], "y": [-3.0, 3.0]}
    start = _start(Frame(), (2.8, 3.5), (-1.0, 1.0), arena)
    opened, a_open = _swung(hc, side, goal), _swung((-1.0, 0.0, 0.0), side, goal)
    regions = _reach_regions(Frame(), hinge.point3(hc), (-1.0, 0.0, 0.0), hinge.point3(opened), a_open, arena)
    scene = {"description": f"Open the {width:.2f} m door of a wall-hung cabinet, hinged on the {hinge_side}, "
                            f"to {goal:.2f} rad",
             "robot": ROBOT, "arena": arena, "start": start, "obstacles": obstacles,
             "objects": {"cabinet_door": _task("cabinet_door", "articulated", hinge, 0.0, "objects/cabinet_door.urdf",
                                               rpy, {"hinge": goal}, 0.05, regions)}}
    rows = [("door width", f"{width:.3f} m", "U(0.3, 0.7) (cabinet width; panel 1 cm narrower)"),
            ("hinge", hinge_side, "left or right (seen from the robot)"),
            ("handle height", f"{handle_h:.3f} m", "U(0.8, 1.5); vertical bar 0.12 m"),
            ("cabinet height", f"{body_h:.3f} m", "U(0.4, 0.8)"), ("cabinet depth", f"{depth:.3f} m", "U(0.3, 0.4)"),
            ("cabinet bottom", f"{bottom:.3f} m", "U(max(0.3, handle - height + 0.08), handle - 0.08)"),
            ("goal angle", f"{goal:.4f} rad", "U(1.0, 1.6)")]
    return SceneDraft(scene, {"objects/cabinet_door.urdf": urdf, "problem.pddl": open_task_pddl(
        "cabinet-door", "cabinet_door", "handle", "opened", "pull the cabinet door open")},
        readme_table(f"A wall-hung cabinet ({width:.2f} m wide) on the wall x = 0, its door hinged on the robot's "
                     f"{hinge_side}; the robot starts 3 m in front of it.", rows))


# -- drawer -------------------------------------------------------------------------------

FACINGS = {"+x": 0.0, "+y": math.pi / 2, "-x": math.pi, "-y": -math.pi / 2}


def _drawer_urdf(width: float, height: float, depth: float, travel: float, facing: str) -> tuple[str, list]:
    """Drawer in its housing (0.02 m walls, 0.01 m gaps, as the shipped drawer); frame
    ``housing`` at the closed body's centre; the drawer slides out along +x."""
    t, g = 0.02, 0.01
    wx, L = -(g + t) / 2, depth + g + t  # the walls run from the open front to the back wall's back
    house = [
        box_geom("top", (L, width + 2 * (g + t), t), (wx, 0, height / 2 + g + t / 2)),
        box_geom("bottom", (L, width + 2 * (g + t), t), (wx, 0, -height / 2 - g - t / 2)),
        box_geom("left", (L, t, height + 2 * g), (wx, width / 2 + g + t / 2, 0)),
        box_geom("right", (L, t, height + 2 * g), (wx, -width / 2 - g - t / 2, 0)),
        box_geom("back", (t, width + 2 * g, height + 2 * g), (-depth / 2 - g - t / 2, 0, 0)),
    ]
    bar = mm(min(0.19, width / 4 + 0.04))
    hx = depth / 2 + 0.06
    posts, bar_geom = bar_handle((hx, 0.0, 0.0), depth / 2, 1, "y", bar, 0.01)
    urdf = robot_urdf("drawer", f"Generated drawer ({width:.3f} x {depth:.3f} x {height:.3f} m, front facing "
                                f"{facing}). Frame `housing`: the closed body's centre; the drawer slides along +x.", [
        link("housing", house),
        joint("slide", "prismatic", "housing", "drawer", axis=(1, 0, 0), limits=(-0.01, mm(travel)), velocity=0.5),
        link("drawer", [box_geom("body", (depth, width, height), (0, 0, 0)), *posts]),
        joint("handle_mount", "fixed", "drawer", "handle", xyz=(hx, 0, 0)),
        link("handle", bar_geom),
    ])
    return urdf, [hx, 0.0, 0.0]


def drawer(rng: np.random.Generator) -> SceneDraft:
    """A drawer whose front is at x = 0 of the cabinet frame (robot side +x), across an aisle
    from a counter; the cabinet frame faces one of four world directions."""
    handle_h = uniform(rng, 0.3, 1.2)
    facing = list(FACINGS)[int(rng.integers(4))]
    pull = uniform(rng, 0.2, 0.6)
    layout = "run" if rng.random() < 0.5 else "free-standing"
    aisle = uniform(rng, 1.2, 2.5)
    width = uniform(rng, 0.4, 0.8)
    height = uniform(rng, 0.15, min(0.3, 2 * (handle_h - 0.1)))
    depth = mm(max(0.45, pull + 0.15))
    cab = Frame(0.0, 0.0, FACINGS[facing])
    urdf, hc = _drawer_urdf(width, height, depth, pull + 0.1, facing)

    outer_w, outer_d = width + 0.06, depth + 0.03
    cab_h = mm(max(0.9, handle_h + height / 2 + 0.1))
    h_lo, h_hi = handle_h - height / 2 - 0.03, handle_h + height / 2 + 0.03  # housing outer faces
    obstacles = {}
    if h_lo - 0.005 > 0.02:
        obstacles["cabinet_below"] = cab.box((outer_d, outer_w, h_lo - 0.005), (-outer_d / 2, 0.0, (h_lo - 0.005) / 2))
    if cab_h - h_hi - 0.005 > 0.02:
        obstacles["cabinet_above"] = cab.box((outer_d, outer_w, cab_h - h_hi - 0.005),
                                             (-outer_d / 2, 0.0, (cab_h + h_hi + 0.005) / 2))
    run = []
    if layout == "run":
        n_left, n_right = int(rng.integers(1, 3)), int(rng.integers(1, 3))
        for sgn, n, tag in ((1, n_left, "left"), (-1, n_right, "right")):
            for i in range(n):
                y = sgn * (outer_w / 2 + 0.005 + 0.3 + i * 0.605)
                obstacles[f"unit_{tag}_{i}"] = cab.box((outer_d, 0.6, cab_h), (-outer_d / 2, y, cab_h / 2))
        span = outer_w / 2 + 0.005 + 0.605 * max(n_left, n_right) + 0.5
        obstacles["back_wall"] = cab.box((WALL_THICKNESS, 2 * span, 2.2), (-outer_d - 0.005 - WALL_THICKNESS / 2, 0.0, 1.1))
        run = [("units beside", f"{n_left} left, {n_right} right", "1 or 2 each side, 0.6 m wide")]
    obstacles["counter"] = cab.box((0.6, 6.0, 0.9), (aisle + 0.3, 0.0, 0.45))
    arena = arena_around(list(obstacles.values()), 0.5)
    start = cab.region((0.45, max(0.45, aisle - 0.45)), (2.2, 2.8), math.pi / 2, 0.2, arena)

    root = [-depth / 2, 0.0, handle_h]
    handle = np.array([root[0] + hc[0], 0.0, handle_h])
    opened = handle + [pull, 0.0, 0.0]
    approach = (-1.0, 0.0, 0.0)
    regions = {}
    for name, h in (("reach", handle), ("final", opened)):
        lo_x, hi_x = h[0] + 0.5, h[0] + 0.7
        if hi_x > aisle - 0.4:  # no room in front: beside the drawer, in the aisle
            lo_x, hi_x = max(0.4, min(h[0], aisle - 0.4) - 0.1), max(0.4, min(h[0], aisle - 0.4))
            ys = (-(width / 2 + 0.55), -(width / 2 + 0.4))
        else:
            ys = (-0.2, 0.2)
        r = cab.region((lo_x, hi_x), ys, math.pi / 2, 0.2, arena)
        regions[name] = r if name == "reach" else {**r, "goal": "opened"}
    obj = _task("drawer", "articulated", Frame(*cab.point(root[0], root[1]), cab.yaw), 0.0, "objects/drawer.urdf",
                grasp_rpy(approach, (0.0, 0.0, 1.0)), {"slide": pull}, 0.02, regions)
    obj["xyz"][2] = mm(handle_h)
    scene = {"description": f"Pull a drawer (handle at {handle_h:.2f} m, front facing {facing}) out {pull:.2f} m "
                            f"across a {aisle:.2f} m aisle ({layout})",
             "robot": ROBOT, "arena": arena, "start": start, "obstacles": obstacles, "objects": {"drawer": obj}}
    rows = [("handle height", f"{handle_h:.3f} m", "U(0.3, 1.2) (the drawer's centre)"),
            ("front facing", facing, "one of +x, +y, -x, -y"), ("pull", f"{pull:.3f} m", "U(0.2, 0.6)"),
            ("layout", layout, "run of cabinets (with a wall behind) or free-standing"),
            ("aisle", f"{aisle:.3f} m", "U(1.2, 2.5) (drawer front to the counter opposite)"),
            ("drawer width", f"{width:.3f} m", "U(0.4, 0.8)"),
            ("drawer height", f"{height:.3f} m", "U(0.15, min(0.3, 2 (handle - 0.1)))"),
            ("drawer depth", f"{depth:.3f} m", "max(0.45, pull + 0.15)"),
            ("cabinet height", f"{cab_h:.3f} m", "max(0.9, top of the housing + 0.07)"), *run]
    return SceneDraft(scene, {"objects/drawer.urdf": urdf, "problem.pddl": open_task_pddl(
        "drawer", "drawer", "handle", "opened", "pull the drawer out")},
        readme_table(f"A drawer at {handle_h:.2f} m in a cabinet facing {facing} ({layout}), pulled out "
                     f"{pull:.2f} m into a {aisle:.2f} m aisle; the robot starts in the aisle 2.2-2.8 m to the side.",
                     rows))


