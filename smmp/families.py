"""Scene families: seeded generators of ordinary problem folders, provided by plugins.

A planner that works on two hand-placed scenes is a demo; a *family* samples many scenes of
one kind (doors of either hand, drawers at any height, ...) so that a method can be measured
on scenes nobody tuned it for. A plugin provides families through the hook
``smmp_scene_families``; each is a :class:`SceneFamily` whose ``sample(rng)`` returns a
:class:`SceneDraft` — the scene as data, nothing written yet.

:func:`generate` turns a draft into a folder: it writes ``scene.toml``, the URDFs and
``problem.pddl``, loads the folder with the real loader (:func:`smmp.problem.load_problem`)
and checks it (:func:`check_scene`) before keeping it; a rejected draft is re-sampled from
the same generator, a bounded number of times. The check does not use the planner's IK: it
asks whether the task is possible *in principle* (docs/scene-families.md):

- the start region holds a collision-free start (the planner's own start sampling);
- no object penetrates an obstacle at its start, along the way to each joint goal, or at a
  pose goal;
- every goal has a grasp whose target, at the object's start, at that goal and, for a
  joint goal, at every one of ``SWEEP_STEPS`` joint values on the way, is within
  the arm's reach envelope (:class:`ReachEnvelope`, derived from the UR5e's link lengths and
  the gripper) from some base pose whose exact box footprint is free, which the base can
  reach from the start on the planner's occupancy grid, and from whose shoulder the straight
  line to the wrist point passes through no obstacle.

Same family and seed, same bytes: every random choice comes from
``numpy.random.default_rng(seed)`` and the files are rendered deterministically.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import types
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from smmp.errors import SmmpError

MAX_SAMPLES = 40  # drafts tried per seed before a family is declared unable to produce a scene
GENERATED_MARK = "<!-- written by smmp generate -->"
README = "README.md"
PENETRATION_TOL = 1e-4  # m: an object may touch an obstacle (resting contact), not sink into it
SWEEP_STEPS = 16  # joint values checked between an object's start and a joint goal


# -- data ---------------------------------------------------------------------------------

def _freeze(v):
    if isinstance(v, Mapping):
        return types.MappingProxyType({k: _freeze(x) for k, x in v.items()})
    if isinstance(v, (list, tuple)):
        return tuple(_freeze(x) for x in v)
    return v


@dataclass(frozen=True)
class SceneDraft:
    """A sampled scene as data: ``scene`` is the ``scene.toml`` table (nested mappings of
    numbers, strings, booleans and lists; the loader's format, docs/problem-format.md),
    ``files`` the other files by relative path (URDFs, ``problem.pddl``), ``readme`` the text
    of the folder's README.md (the sampled numbers). Frozen all the way down."""

    scene: Mapping[str, Any]
    files: Mapping[str, str]
    readme: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "scene", _freeze(self.scene))
        object.__setattr__(self, "files", types.MappingProxyType(dict(self.files)))


@dataclass(frozen=True)
class SceneFamily:
    """A named scene generator: ``sample(rng) -> SceneDraft`` draws every number from ``rng``."""

    name: str
    summary: str
    sample: Callable[[np.random.Generator], SceneDraft]
    plugin: str = ""  # filled in by the registry


@dataclass(frozen=True)
class Generated:
    """A folder :func:`generate` wrote: on which sample it was accepted, and why the earlier
    samples were rejected."""

    family: str
    seed: int
    folder: Path
    samples: int
    rejected: tuple[str, ...] = field(default_factory=tuple)


# -- TOML ---------------------------------------------------------------------------------

def _toml_value(v, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise SmmpError(f"{where}: {v!r} is not a finite number")
        text = format(round(v, 7), ".7f").rstrip("0")
        text = text + "0" if text.endswith(".") else text
        return "0.0" if text in ("-0.0",) else text
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x, where) for x in v) + "]"
    raise SmmpError(f"{where}: cannot write {type(v).__name__} {v!r} to TOML")


def toml_text(table: Mapping[str, Any], header: str = "") -> str:
    """Render nested mappings as TOML: scalars first, then one ``[a.b.c]`` section per
    sub-table, in insertion order (so the same table always gives the same bytes)."""
    lines = [f"# {line}".rstrip() for line in header.splitlines()]

    def emit(path: tuple[str, ...], t: Mapping) -> None:
        scalars = [(k, v) for k, v in t.items() if not isinstance(v, Mapping)]
        subs = [(k, v) for k, v in t.items() if isinstance(v, Mapping)]
        if path and (scalars or not subs):
            lines.extend(["", f"[{'.'.join(path)}]"])
        for k, v in scalars:
            lines.append(f"{k} = {_toml_value(v, '.'.join((*path, k)))}")
        for k, v in subs:
            emit((*path, k), v)

    emit((), table)
    return "\n".join(lines).lstrip("\n") + "\n"


# -- writing ------------------------------------------------------------------------------

def write_draft(draft: SceneDraft, folder: Path, header: str = "") -> None:
    """Write the draft's ``scene.toml`` and files into ``folder`` (which must exist)."""
    for rel, text in sorted(draft.files.items()):
        p = folder / rel
        if Path(rel).is_absolute() or not p.resolve().is_relative_to(folder.resolve()):
            raise SmmpError(f"scene draft: file {rel!r} leaves the problem folder")
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    (folder / "scene.toml").write_text(toml_text(draft.scene, header), encoding="utf-8")


def _readme(family: SceneFamily, seed: int, draft: SceneDraft, samples: int, rejected: list[str]) -> str:
    lines = [GENERATED_MARK, "", f"# `{draft.scene.get('name', family.name)}` — a `{family.name}` scene, seed {seed}",
             "", f"Written by `smmp generate {family.name} --seed {seed}`: {family.summary}.", "",
             draft.readme.strip(), "",
             f"Accepted at sample {samples} of at most {MAX_SAMPLES} (checks: docs/scene-families.md)."]
    if rejected:
        lines += ["", "Rejected samples:", ""] + [f"{i}. {r}" for i, r in enumerate(rejected, 1)]
    return "\n".join(lines) + "\n"


def _replace_folder(tmp: Path, out_dir: Path) -> None:
    if out_dir.exists():
        readme = out_dir / README
        ours = readme.is_file() and readme.read_text(encoding="utf-8", errors="replace").startswith(GENERATED_MARK)
        if not ours:
            raise SmmpError(f"{out_dir}: exists and was not written by smmp generate; remove it or choose another --out")
        shutil.rmtree(out_dir)
    os.replace(tmp, out_dir)


def generate(family: SceneFamily, seed: int, out_dir: str | Path) -> Generated:
    """Sample ``family`` with ``default_rng(seed)`` until a draft passes :func:`check_scene`
    (at most :data:`MAX_SAMPLES`), and write it as the problem folder ``out_dir`` (named
    after it). A folder an earlier ``generate`` wrote there is replaced; anything else there
    is an error."""
    from smmp.problem import load_problem

    out_dir = Path(out_dir)
    name = out_dir.name
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    rejected: list[str] = []
    header = (f"Generated by `smmp generate {family.name} --seed {seed}` (family plugin {family.plugin or '?'}).\n"
              "The sampled numbers: README.md in this folder; the family: docs/scene-families.md.")
    for sample in range(1, MAX_SAMPLES + 1):
        draft = family.sample(rng)
        if not isinstance(draft, SceneDraft):
            raise SmmpError(f"family {family.name!r}: sample() returned {type(draft).__name__}, not a SceneDraft")
        draft = SceneDraft({"name": name, **{k: v for k, v in draft.scene.items() if k != "name"}}, draft.files,
                           draft.readme)
        tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=out_dir.parent))
        try:
            write_draft(draft, tmp, header)
            try:
                problem = load_problem(tmp)
            except SmmpError as exc:
                raise SmmpError(f"family {family.name!r}, seed {seed}: the sampled scene does not load "
                                f"(a bug in the family): {exc}") from None
            reason = check_scene(problem)
            if not reason:
                (tmp / README).write_text(_readme(family, seed, draft, sample, rejected), encoding="utf-8")
                _replace_folder(tmp, out_dir)
                return Generated(family.name, seed, out_dir, sample, tuple(rejected))
            rejected.append(reason)
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
    raise SmmpError(f"family {family.name!r}, seed {seed}: no valid scene in {MAX_SAMPLES} samples "
                    f"(last rejected: {rejected[-1]})")


# -- the check ----------------------------------------------------------------------------

@dataclass(frozen=True)
class ReachEnvelope:
    """Where the arm can put its wrist, from the robot model (mobile UR5e, standard DH).

    The shoulder-lift joint's origin ``P2`` sits on the pan axis, which passes through the base
    centre, ``shoulder_height`` above the floor (base frame height + arm mount + d1), so it
    does not depend on the base yaw. Between ``P2`` and the wrist-1 origin ``P4`` lie the upper
    arm and the forearm in one plane normal to the lift axis: ``|P4 - P2| <= |a2| + |a3|``.
    ``P5 = P4 + d4 z4`` with ``z4`` parallel to the lift axis, so
    ``|P5 - P2| = sqrt(|P4 - P2|^2 + d4^2)``; the wrist-3 origin ``P6 = P5 + d5 z5`` adds at most
    d5. ``P6`` lies on the tool axis ``d6`` behind the flange, and the tcp is ``tcp_offset``
    ahead of the flange, so for a tcp target with approach ``a`` the wrist point is
    ``tcp - (d6 + tcp_offset) a`` and must satisfy ``|P6 - P2| <= radius``.
    ``margin`` keeps clear of the fully stretched (singular) arm."""

    shoulder_height: float
    radius: float
    wrist_offset: float
    margin: float = 0.05

    @property
    def usable(self) -> float:
        return self.radius - self.margin

    def wrist_point(self, T_tcp: np.ndarray) -> np.ndarray:
        return T_tcp[:3, 3] - self.wrist_offset * T_tcp[:3, 2]


def reach_envelope(robot) -> ReachEnvelope:
    """The :class:`ReachEnvelope` of ``robot`` (only ``mobile_ur5e`` has one)."""
    from smmp import robot as robots

    if robot.name != "mobile_ur5e":
        raise SmmpError(f"robot {robot.name!r}: no reach envelope (scene checks know the mobile UR5e only)")
    d, a = robots.UR5E_DH["d"], robots.UR5E_DH["a"]
    radius = math.hypot(abs(a[1]) + abs(a[2]), d[3]) + d[4]
    return ReachEnvelope(shoulder_height=robot.base_height + robots.ARM_MOUNT_Z + d[0], radius=radius,
                         wrist_offset=d[5] + robots.GRIPPER_TCP)


def _inside(shape, pose: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Which of the world points ``pts`` (k, 3) lie inside a primitive shape at ``pose``."""
    from smmp.kinematics.tree import Box, Capsule, Cylinder, Sphere

    local = (pts - pose[:3, 3]) @ pose[:3, :3]
    if isinstance(shape, Box):
        return np.all(np.abs(local) <= np.asarray(shape.size) / 2, axis=1)
    if isinstance(shape, Sphere):
        return np.linalg.norm(local, axis=1) <= shape.radius
    if isinstance(shape, Cylinder):
        return (np.hypot(local[:, 0], local[:, 1]) <= shape.radius) & (np.abs(local[:, 2]) <= shape.length / 2)
    if isinstance(shape, Capsule):
        z = np.clip(local[:, 2], -shape.length / 2, shape.length / 2)
        return np.linalg.norm(local - np.column_stack([0 * z, 0 * z, z]), axis=1) <= shape.radius
    return np.zeros(len(pts), dtype=bool)  # meshes: not checked


def _world_at(problem, start_pose, obj_name: str, joints: Mapping[str, float] | None = None,
              root_pose: np.ndarray | None = None):
    from smmp.world import initial_world

    world = initial_world(problem, start_pose)
    if joints:
        world.object_joints[obj_name].update(joints)
    if root_pose is not None:
        world.object_poses[obj_name] = root_pose
    return world


def _goal_root_pose(obj, goal) -> np.ndarray:
    """World pose of the object's root when ``goal``'s link is at the goal pose (a position
    goal keeps the link's start orientation)."""
    from smmp.kinematics.se3 import inv

    poses = obj.link_poses()
    T_link = goal.pose.copy()
    if goal.position_only:
        T_link[:3, :3] = poses[goal.link][:3, :3]
    return T_link @ inv(poses[goal.link]) @ obj.pose


def _object_clearance(problem, obj, joints=None, root_pose=None) -> tuple[float, str]:
    """Smallest signed distance between the object (at ``joints``/``root_pose``) and the
    static obstacles, with the obstacle's name."""
    from smmp.kinematics.collision import pair_distances
    from smmp.kinematics.compile import compile_tree

    static = [(o.name, o.shape, o.pose) for o in problem.scene.obstacles.values()]
    if not static or not any(link.geometries for link in obj.tree.links.values()):
        return math.inf, ""
    c = compile_tree(obj.tree, obj.pose if root_pose is None else root_pose, static=static, self_collision=False)
    values = {**obj.joints, **(joints or {})}
    q = np.array([values[n] for n in c.joint_names], dtype=float)
    res = pair_distances(c, q)
    if len(res.distance) == 0:
        return math.inf, ""
    k = int(np.argmin(res.distance))
    return float(res.distance[k]), c.pair_names[int(res.pair_ids[k])][1]


def _penetration(problem, obj) -> str:
    states: list[tuple[str, dict | None, np.ndarray | None]] = [("at its start", None, None)]
    for g in obj.goals.values():
        if g.kind == "joints":
            for s in np.linspace(0.0, 1.0, SWEEP_STEPS + 1)[1:]:
                js = {j: obj.joints[j] + s * (v - obj.joints[j]) for j, v in g.joints.items()}
                states.append((f"on the way to goal {g.name} ({', '.join(f'{j}={v:.3f}' for j, v in js.items())})",
                               js, None))
        else:
            states.append((f"at goal {g.name}", None, _goal_root_pose(obj, g)))
    for what, joints, root in states:
        d, other = _object_clearance(problem, obj, joints, root)
        if d < -PENETRATION_TOL:
            return f"objects.{obj.name}: penetrates obstacles.{other} by {-d * 1000:.0f} mm {what}"
    return ""


def _reach_free(problem, env: ReachEnvelope, world, T_tcp: np.ndarray, start_xy, clearance: float) -> bool:
    """Is there a base pose, free (exact box footprint at some yaw, ``clearance``), inside the
    arena, connected to ``start_xy`` on the occupancy grid, whose shoulder has ``T_tcp``'s
    wrist point in the envelope and a straight obstacle-free line to it?"""
    from smmp.actions import base_footprint, base_grid
    from smmp.world import static_geometry

    w = env.wrist_point(T_tcp)
    dz = w[2] - env.shoulder_height
    if abs(dz) >= env.usable:
        return False
    rho = math.sqrt(env.usable ** 2 - dz ** 2)
    radii = np.arange(0.0, rho + 1e-9, 0.05)
    angles = np.linspace(0.0, 2 * math.pi, 48, endpoint=False)
    xy = np.unique(np.round(np.array([(w[0] + r * math.cos(t), w[1] + r * math.sin(t))
                                      for r in radii for t in angles]), 6), axis=0)
    arena = problem.scene.arena
    xy = xy[(xy[:, 0] >= arena.x[0]) & (xy[:, 0] <= arena.x[1]) & (xy[:, 1] >= arena.y[0]) & (xy[:, 1] <= arena.y[1])]
    if not len(xy):
        return False
    static = static_geometry(problem, world)
    footprint = base_footprint(problem, static)
    free = np.zeros(len(xy), dtype=bool)
    for yaw in np.linspace(0.0, math.pi, 12, endpoint=False):  # the box is symmetric under a half turn
        free |= ~footprint.blocked(xy, float(yaw), clearance)
    if not free.any():
        return False
    grid = base_grid(problem, footprint)
    s = np.linspace(0.0, 1.0, 40)[:, None]
    for p in xy[free]:
        if not grid.reachable(start_xy, p):
            continue
        shoulder = np.array([p[0], p[1], env.shoulder_height])
        line = shoulder + s * (w - shoulder)
        if not any(_inside(shape, pose, line).any() for _, shape, pose in static):
            return True
    return False


def _goal_states(problem, start, obj, goal, grasp):
    """``(what, world, grasp target)`` of each state the object passes through while held
    towards ``goal``: the goal itself first, then, for a joint goal, the joint values on
    the way (``SWEEP_STEPS``; a door's swing, a drawer's stroke). A door's handle can be in
    reach closed and open but out of reach half-way, where the base cannot yet pass the
    leaf; that scene is impossible however it is planned."""
    if goal.kind != "joints":
        from smmp.kinematics.fk import forward_kinematics

        root = _goal_root_pose(obj, goal)
        T_link = forward_kinematics(obj.tree, obj.joints, root)[grasp.link]
        yield f"at goal {goal.name}", _world_at(problem, start, obj.name, root_pose=root), T_link @ grasp.pose
        return
    for s in np.linspace(1.0, 0.0, SWEEP_STEPS + 1)[:-1]:
        js = {j: obj.joints[j] + s * (v - obj.joints[j]) for j, v in goal.joints.items()}
        what = (f"at goal {goal.name}" if s == 1.0 else
                f"on the way to goal {goal.name} ({', '.join(f'{j}={v:.3f}' for j, v in js.items())})")
        yield what, _world_at(problem, start, obj.name, joints=js), obj.link_poses(js)[grasp.link] @ grasp.pose


def check_scene(problem, start_seed: int = 0) -> str:
    """Why ``problem`` cannot be planned even in principle, or ``""`` when it passes (see
    the module docstring). Uses no IK: a passing scene may still be hard for a planner."""
    from smmp.actions import PlanningSettings
    from smmp.orchestrator import sample_start

    try:
        start = sample_start(problem, np.random.default_rng(start_seed))
    except SmmpError as exc:
        return f"start: {exc}"
    for obj in problem.scene.objects.values():
        reason = _penetration(problem, obj)
        if reason:
            return reason
    env = reach_envelope(problem.robot)
    clearance = PlanningSettings().safety_distance
    start_xy = np.array(start[:2])
    for obj in problem.scene.objects.values():
        if not obj.goals:
            continue
        at_start = {g: _reach_free(problem, env, _world_at(problem, start, obj.name),
                                   obj.link_poses()[grasp.link] @ grasp.pose, start_xy, clearance)
                    for g, grasp in obj.grasps.items()}
        for goal in obj.goals.values():
            ok, state = False, "at its start"
            for g, grasp in obj.grasps.items():
                if not at_start[g]:
                    continue
                state = next((what for what, world, T in _goal_states(problem, start, obj, goal, grasp)
                              if not _reach_free(problem, env, world, T, start_xy, clearance)), "")
                if not state:
                    ok = True
                    break
            if not ok:
                where = ("no grasp of it is" if not any(at_start.values()) else "none of its grasps reachable at "
                         "the start is")
                return (f"objects.{obj.name}: {where} within the arm's reach ({env.usable:.3f} m from the shoulder at "
                        f"{env.shoulder_height:.4f} m) from a free base pose the robot can drive to, {state}")
    return ""
