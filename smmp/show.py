"""Replay a plan result from above: a figure of the whole plan (the 3D page: smmp.viewer3d).

Frames are recomputed from the result file alone (joint names + waypoints per step) and
the problem folder, so any method's result can be shown. The view is the floor plane:
shape footprints are the convex hulls of their bounding boxes projected on it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

from smmp.errors import SmmpError
from smmp.plots import save_figure
from smmp.kinematics.fk import forward_kinematics
from smmp.kinematics.se3 import inv
from smmp.world import floor_pose, half_extents, initial_world, object_link_poses

_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def footprint(shape, pose: np.ndarray) -> np.ndarray:
    """(k, 2) polygon: the floor projection of the shape's bounding box."""
    pts = (pose[:3, :3] @ (_CORNERS * half_extents(shape)).T).T + pose[:3, 3]
    xy = pts[:, :2]
    return xy[ConvexHull(xy).vertices]


@dataclass
class Frame:
    step: int
    action: str
    base: np.ndarray  # (x, y, yaw)
    robot: list[np.ndarray]  # polygons of robot link shapes
    objects: list[np.ndarray]  # polygons of object link shapes


def load_result(path: str | Path) -> dict:
    """A result file, checked against its schema (:mod:`smmp.resultfile`)."""
    from smmp.resultfile import load_result as checked

    return checked(path)


def _shapes(tree, poses):
    return [footprint(g.shape, poses[name] @ g.origin) for name, link in tree.links.items() for g in link.geometries]


def frames(problem, result: dict, where: str = "result") -> list[Frame]:
    from smmp.replay import step_action

    robot = problem.robot
    world = initial_world(problem, tuple(result["start"]))
    held = []  # (object, grasp, grasped link, ee -> link): the gripper's, then a held tool tip's
    out = []
    for i, step in enumerate(result["steps"]):
        traj = step.get("trajectory")
        if not traj:
            continue
        step_action(problem, step, f"{where}: steps[{i}]")  # names a verb, object and param of this scene
        missing = [n for n in robot.arm_joints if n not in traj["joint_names"]]
        if missing:
            raise SmmpError(f"{where}: steps[{i}].trajectory: no joint {missing[0]!r} of the robot")
        names = traj["joint_names"]
        for q in np.asarray(traj["waypoints"], dtype=float):
            values = dict(zip(names, q))
            base = {k: values[k] for k in robot.base_joints if k in values}
            arm = {k: values[k] for k in robot.arm_joints}
            rposes = forward_kinematics(robot.tree, arm, robot.base_pose(base))
            for name, obj in problem.scene.objects.items():
                world.object_joints[name].update({j: values[j] for j in obj.joints if j in values})
            for name, grasp, link, attach in held:  # a tool and what its tip holds move with the hand
                if problem.object(name).root_held_by(grasp) != "fixed":
                    rel = forward_kinematics(problem.object(name).tree, world.object_joints[name])  # root at identity
                    world.object_poses[name] = rposes[robot.ee_link] @ attach @ inv(rel[link])
            objects = []
            for name, obj in problem.scene.objects.items():
                objects += _shapes(obj.tree, object_link_poses(problem, world, name))
            out.append(Frame(i, step["action"], floor_pose(base), _shapes(robot.tree, rposes), objects))
        if step["verb"] == "pick-akr" and step["success"]:
            obj_name = step["object"]
            link = problem.object(obj_name).grasps[step["param"]].link
            T_link = object_link_poses(problem, world, obj_name)[link]
            held.append((obj_name, step["param"], link, inv(rposes[robot.ee_link]) @ T_link))
        elif step["verb"] == "place-akr":
            held = [h for h in held if h[0] != step["object"]]
    return out


def static_polygons(problem) -> list[tuple[str, np.ndarray]]:
    return [(o.name, footprint(o.shape, o.pose)) for o in problem.scene.obstacles.values()]


PANELS_FROM = 5  # a plan of this many actions also gets one panel per action


def palette(n: int) -> list:
    """``n`` colours, one per action: matplotlib's default cycle for up to 10, then the
    saturated ``Dark2`` and ``Set1`` after it (up to 27), then evenly spaced along ``turbo``."""
    import matplotlib.pyplot as plt

    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if n <= 10:
        return cycle
    more = list(cycle) + [plt.get_cmap("Dark2")(i) for i in range(8)] + [plt.get_cmap("Set1")(i) for i in range(9)]
    if n <= len(more):
        return more[:n]
    return [plt.get_cmap("turbo")(i / (n - 1)) for i in range(n)]


def figure(problem, result: dict, out_base: Path, every: int = 4, where: str = "result") -> list[Path]:
    """The plan from above. Up to ``PANELS_FROM - 1`` actions: one view with the robot
    outlined every ``every`` waypoints. Longer plans: an overview (each action's base path,
    numbered, and the robot where each action ends) above one zoomed panel per action."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from smmp.replay import replay

    fr = frames(problem, result, where)
    replayed = {r.index: r for r in replay(problem, result, where=where)}
    steps = sorted({f.step for f in fr})
    colors = palette(len(result["steps"]))
    if len(steps) < PANELS_FROM:
        fig, ax = plt.subplots(figsize=(8, 7))
        _scene(ax, problem)
        for k, f in enumerate(fr):
            if k % every == 0 or k == len(fr) - 1:
                _outline(ax, f, colors[f.step % len(colors)])
        _paths(ax, fr, steps, colors, numbered=False)
        _markers(ax, problem, result, replayed.values())
        ax.legend(fontsize=7, loc="best")
        _title(ax, result)
        return save_figure(fig, out_base)
    cols = min(6, len(steps))
    rows = -(-len(steps) // cols)
    arena = problem.scene.arena
    over_h = 2.9 * cols * 0.62 * (arena.y[1] - arena.y[0]) / (arena.x[1] - arena.x[0])
    fig = plt.figure(figsize=(2.9 * cols, over_h + 2.6 * rows))
    grid = fig.add_gridspec(1 + rows, cols, height_ratios=[over_h] + [2.6] * rows)
    ax = fig.add_subplot(grid[0, :])
    _scene(ax, problem)
    for step in steps:  # the robot where each action ends: the plan's key configurations
        last = [f for f in fr if f.step == step][-1]
        _outline(ax, last, colors[step % len(colors)], objects=step == steps[-1])
    _paths(ax, fr, steps, colors, numbered=True)
    _markers(ax, problem, result, replayed.values())
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    _title(ax, result)
    for n, step in enumerate(steps):
        pax = fig.add_subplot(grid[1 + n // cols, n % cols])
        mine = [f for f in fr if f.step == step]
        _scene(pax, problem)
        for k, f in enumerate(mine):
            if k % every == 0 or k == len(mine) - 1:
                _outline(pax, f, colors[step % len(colors)], objects=k == len(mine) - 1)
        _paths(pax, fr, [step], colors, numbered=False)
        if step in replayed:
            _markers(pax, problem, None, [replayed[step]])
        _zoom(pax, mine, [replayed[step]] if step in replayed else [])
        pax.set_title(f"{step + 1}. {mine[0].action}", fontsize=7)
        pax.tick_params(labelsize=6)
        pax.set_xlabel("")
        pax.set_ylabel("")
    return save_figure(fig, out_base)


def _scene(ax, problem) -> None:
    from matplotlib.patches import Polygon

    for _, poly in static_polygons(problem):
        ax.add_patch(Polygon(poly, closed=True, color="0.55"))
    arena = problem.scene.arena
    ax.set_xlim(*arena.x)
    ax.set_ylim(*arena.y)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _outline(ax, f: Frame, color, objects: bool = True) -> None:
    from matplotlib.patches import Polygon

    if objects:
        for poly in f.objects:
            ax.add_patch(Polygon(poly, closed=True, fill=False, ec="tab:brown", lw=0.6, alpha=0.6))
    for poly in f.robot:
        ax.add_patch(Polygon(poly, closed=True, fill=False, ec=color, lw=0.6, alpha=0.7))


def _paths(ax, fr: list[Frame], steps, colors, numbered: bool) -> None:
    """Each action's base path in its colour (with its number at the path's end)."""
    for step in steps:
        pts = np.array([f.base[:2] for f in fr if f.step == step])
        c = colors[step % len(colors)]
        action = [f.action for f in fr if f.step == step][0]
        ax.plot(pts[:, 0], pts[:, 1], "-", color=c, lw=2, label=f"{step + 1}. {action}" if numbered else action)
        if numbered:
            ax.annotate(str(step + 1), pts[-1], fontsize=7, fontweight="bold", color=c, ha="center", va="center",
                        bbox={"boxstyle": "circle,pad=0.15", "fc": "white", "ec": c, "lw": 0.8}, zorder=6)


def _zoom(ax, mine: list[Frame], replayed, margin: float = 0.3, least: float = 2.5) -> None:
    """Limit the axes to the action's robot (every waypoint) and its target (a pick's
    grasp, a pose goal) plus ``margin``, at least ``least`` metres a side."""
    targets = [np.asarray(r.problem.goal.pose)[:2, 3] for r in replayed if hasattr(r.problem.goal, "pose")]
    pts = np.vstack([poly for f in mine for poly in f.robot] + [t[None] for t in targets])
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    mid, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, least / 2)
    ax.set_xlim(mid[0] - half[0], mid[0] + half[0])
    ax.set_ylim(mid[1] - half[1], mid[1] + half[1])


def _title(ax, result: dict) -> None:
    status = "success" if result["success"] else f"failed: {result['failure_reason'][:60]}"
    ax.set_title(f"{result['problem']} [{result.get('method', '?')}] seed {result.get('seed')}: {status}", fontsize=9)


def _markers(ax, problem, result: dict | None, replayed) -> None:
    """The start pose (with ``result``), each pick's grasp target and each place's goal
    state among the ``replayed`` steps."""
    from matplotlib.patches import Polygon

    if result is not None:
        x, y, yaw = (float(v) for v in result["start"])
        ax.plot(x, y, "o", ms=8, mfc="white", mec="k", label="start", zorder=5)
        ax.annotate("", (x + 0.5 * np.cos(yaw), y + 0.5 * np.sin(yaw)), (x, y), arrowprops={"arrowstyle": "->"})
    labelled = set()
    for step in replayed:
        goal, spec = step.problem.goal, step.spec
        if spec.verb == "pick-akr":
            p = np.asarray(goal.pose)[:3, 3]
            ax.plot(p[0], p[1], "x", color="tab:red", ms=8, mew=2, zorder=5,
                    label=None if "grasp" in labelled else "grasp target")
            labelled.add("grasp")
            continue
        g = problem.object(spec.object).goals[spec.param]
        if g.kind == "pose":
            ax.plot(g.pose[0, 3], g.pose[1, 3], "*", color="tab:green", ms=12, zorder=5,
                    label=None if "goal" in labelled else "goal")
        else:
            world = step.world.copy()
            world.object_joints[spec.object].update(g.joints)
            obj = problem.object(spec.object)
            poses = object_link_poses(problem, world, spec.object)
            for link, lk in obj.tree.links.items():
                for geom in lk.geometries:
                    ax.add_patch(Polygon(footprint(geom.shape, poses[link] @ geom.origin), closed=True, fill=False,
                                         ec="tab:green", ls="--", lw=1.2,
                                         label=None if "goal" in labelled else "goal state"))
                    labelled.add("goal")
        labelled.add("goal")
        labelled.add("goal")
