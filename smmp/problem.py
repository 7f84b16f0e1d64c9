"""Problem folders: ``problems/<name>/scene.toml`` + object URDFs + ``problem.pddl``.

The format is documented in ``docs/problem-format.md``. :func:`load_problem` reads a folder
(or a path to its ``scene.toml``), checks everything a planner would otherwise trip over
later, and returns plain dataclasses. Every error is one :class:`SmmpError` line naming the
file and the field, e.g.::

    problems/x/scene.toml: objects.door.grasps.handle.link: no link 'hndl' in objects/door.urdf (links: base, panel, handle)

Poses are 4x4 numpy arrays; ``xyz`` + ``rpy`` in files (URDF roll-pitch-yaw, radians).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from smmp import angles
from smmp.binding import Action, bind_action, parse_pinned
from smmp.errors import SmmpError
from smmp.kinematics.compile import check_meshes
from smmp.kinematics.fk import forward_kinematics
from smmp.kinematics.se3 import transform
from smmp.kinematics.tree import Box, Capsule, Cylinder, Geometry, KinematicTree, Sphere
from smmp.kinematics.urdf import load_urdf
from smmp.limits import MAX_ARENA_SIDE_M, MAX_COORDINATE_M, MAX_GRID_CELLS, safe_name, toml_loads
from smmp.robot import RobotModel, robot_by_name

SCENE_FILE = "scene.toml"
DEFAULT_PDDL = "problem.pddl"
OBJECT_KINDS = ("articulated", "rigid", "tool")
ROOT_CONSTRAINTS = ("fixed", "planar", "floating")
DEFAULT_ROOT = {"articulated": "fixed", "rigid": "floating", "tool": "floating"}
SHAPES = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",), "capsule": ("radius", "length")}
DEFAULT_JOINT_TOLERANCE = 0.05  # rad or m
DEFAULT_POSITION_TOLERANCE = 0.02  # m
DEFAULT_ANGLE_TOLERANCE = 0.05  # rad
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")
FULL_TURN = (-math.pi, math.pi)


# -- data -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle of base positions with a yaw interval (all bounds inclusive).

    Used for the robot's start region and for the baselines' base-pose regions (``goal``:
    the object goal a ``final`` region belongs to, if any).
    """

    x: tuple[float, float]
    y: tuple[float, float]
    yaw: tuple[float, float] = FULL_TURN
    goal: str | None = None

    def contains(self, x: float, y: float, yaw: float | None = None) -> bool:
        """Inside the rectangle, and (when given) ``yaw`` in the interval modulo 2π."""
        ok = self.x[0] <= x <= self.x[1] and self.y[0] <= y <= self.y[1]
        if yaw is not None:
            ok = ok and angles.within(yaw, *self.yaw)
        return ok

    def sample(self, rng: np.random.Generator) -> tuple[float, float, float]:
        """One uniform (x, y, yaw), the yaw wrapped into (−π, π]; collision rejection is the
        caller's job."""
        return (float(rng.uniform(*self.x)), float(rng.uniform(*self.y)), angles.wrap(rng.uniform(*self.yaw)))

    @property
    def center(self) -> tuple[float, float, float]:
        return (sum(self.x) / 2, sum(self.y) / 2, sum(self.yaw) / 2)


@dataclass(frozen=True)
class Arena:
    """Bounds of the floor area planners may use (the A* map)."""

    x: tuple[float, float]
    y: tuple[float, float]

    def contains(self, x: float, y: float) -> bool:
        return self.x[0] <= x <= self.x[1] and self.y[0] <= y <= self.y[1]


@dataclass
class Obstacle:
    """A static collision shape; ``pose`` is the world pose of the shape's centre."""

    name: str
    shape: Box | Cylinder | Sphere | Capsule
    pose: np.ndarray

    @property
    def geometry(self) -> Geometry:
        return Geometry(self.shape, self.pose, self.name)


@dataclass
class Grasp:
    """Pose of the robot's end-effector link (``RobotModel.ee_link``) in ``link``'s frame;
    for a tool grasp (``tool`` names a tool object), pose of that tool's ``tip`` link: the
    held tool's tip attaches to ``link`` (a stick pushing a door)."""

    name: str
    link: str
    pose: np.ndarray
    tool: str | None = None
    root: str | None = None  # the object's root constraint while this grasp holds it (None: the object's)


@dataclass
class Goal:
    """A named target state of an object.

    Joint goal (``kind == "joints"``): every joint in ``joints`` within ``tolerance`` of its
    value (object's own joint convention, rad or m). Pose goal (``kind == "pose"``): world
    position of ``link`` within ``tolerance`` m and, unless ``position_only``, orientation
    within ``angle_tolerance`` rad of ``pose``.
    """

    name: str
    joints: dict[str, float] = field(default_factory=dict)
    tolerance: float = DEFAULT_JOINT_TOLERANCE
    link: str | None = None
    pose: np.ndarray | None = None
    position_only: bool = True
    angle_tolerance: float = DEFAULT_ANGLE_TOLERANCE
    support: str | None = None  # pose goals: the obstacle or object the placed object rests on

    @property
    def kind(self) -> str:
        return "joints" if self.link is None else "pose"


@dataclass
class SceneObject:
    """An object with kinematics: its tree, where its root is, and what can be done with it.

    ``root`` is the root constraint: ``fixed`` (held at ``pose``: the AKR chain constraint),
    ``planar`` (keeps z, roll, pitch: pushed along the floor) or ``floating`` (none).
    ``joints`` holds the initial value of every moving joint. ``tip`` (tools only) is the
    link other objects' tool grasps attach to. A grasp may name its own root constraint
    (:meth:`root_held_by`): trash swept along the floor by a broom's head (``planar``) is
    lifted by the gripper (``floating``).
    """

    name: str
    kind: str
    urdf: Path
    tree: KinematicTree
    pose: np.ndarray
    root: str
    joints: dict[str, float]
    grasps: dict[str, Grasp] = field(default_factory=dict)
    goals: dict[str, Goal] = field(default_factory=dict)
    regions: dict[str, Region] = field(default_factory=dict)
    tip: str | None = None

    def root_held_by(self, grasp: str) -> str:
        """The root constraint while grasp ``grasp`` holds the object."""
        return self.grasps[grasp].root or self.root

    def link_poses(self, q: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
        """World pose of every link, at the initial joint values overridden by ``q``."""
        return forward_kinematics(self.tree, {**self.joints, **(q or {})}, self.pose)


@dataclass
class Scene:
    arena: Arena
    obstacles: dict[str, Obstacle] = field(default_factory=dict)
    objects: dict[str, SceneObject] = field(default_factory=dict)


@dataclass
class Problem:
    name: str
    folder: Path
    scene_file: Path
    robot: RobotModel
    scene: Scene
    start: Region
    pddl: Path | None = None  # the task layer's PDDL problem (reserved; read by task planners)
    actions: tuple[Action, ...] | None = None  # pinned action sequence (None: planned from the PDDL)
    description: str = ""

    def object(self, name: str) -> SceneObject:
        if name not in self.scene.objects:
            raise SmmpError(f"{self.scene_file}: no object {name!r} (objects: {', '.join(self.scene.objects) or 'none'})")
        return self.scene.objects[name]


# -- loading --------------------------------------------------------------------------------

TOP_KEYS = ("name", "description", "robot", "base", "arena", "start", "obstacles", "objects", "pddl", "actions")
OBJECT_KEYS = ("kind", "urdf", "root", "xyz", "rpy", "joints", "grasps", "goals", "regions", "tip")
GRASP_KEYS = ("link", "xyz", "rpy", "tool", "root")
GOAL_KEYS = ("joints", "tolerance", "link", "xyz", "rpy", "angle_tolerance", "support")
REGION_KEYS = ("x", "y", "yaw", "goal")


def load_problem(path: str | Path) -> Problem:
    """Load and validate a problem folder (or its ``scene.toml``)."""
    path = Path(path)
    if path.is_dir():
        folder, scene_file = path, path / SCENE_FILE
        if not scene_file.is_file():
            raise SmmpError(f"{path}: no {SCENE_FILE} in this folder (a problem folder needs one; "
                            "see docs/problem-format.md)")
    elif path.is_file():
        folder, scene_file = path.parent, path
    else:
        raise SmmpError(f"{path}: no such problem folder or scene file")
    try:
        data = toml_loads(scene_file.read_text(encoding="utf-8"), str(scene_file))
    except tomllib.TOMLDecodeError as e:
        raise SmmpError(f"{scene_file}: invalid TOML: {_one_line(str(e))}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SmmpError(f"{scene_file}: cannot read: {_one_line(str(e))}") from None
    return _Loader(scene_file, folder).problem(data)


def _one_line(s: str) -> str:
    return " ".join(s.split())


class _Loader:
    def __init__(self, scene_file: Path, folder: Path):
        self.file = scene_file
        self.folder = folder

    # -- primitive checks -------------------------------------------------------------------
    def fail(self, fld: str, what: str):
        raise SmmpError(_one_line(f"{self.file}: {fld}: {what}"))

    def table(self, v, fld: str, allowed, required=()) -> dict:
        if not isinstance(v, dict):
            self.fail(fld, f"expected a table, got {_show(v)}")
        for k in v:
            if k not in allowed:
                self.fail(f"{fld}.{k}" if fld else k, f"unknown key; allowed: {', '.join(allowed)}")
        for k in required:
            if k not in v:
                self.fail(f"{fld}.{k}" if fld else k, "missing (required)")
        return v

    def named_tables(self, v, fld: str) -> dict:
        """A table of named sub-tables (``[objects.door]``, ``[objects.door.grasps.handle]``)."""
        if not isinstance(v, dict):
            self.fail(fld, f"expected a table of named entries, got {_show(v)}")
        for name, sub in v.items():
            if not NAME_RE.match(name):
                self.fail(f"{fld}.{name}", "bad name: use letters, digits, '_' or '-', starting with a letter")
            if not isinstance(sub, dict):
                self.fail(f"{fld}.{name}", f"expected a table, got {_show(sub)}")
        return v

    def string(self, v, fld: str) -> str:
        if not isinstance(v, str) or not v.strip():
            self.fail(fld, f"expected a non-empty string, got {_show(v)}")
        return v

    def number(self, v, fld: str, positive: bool = False, bound: float | None = None) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(fld, f"expected a number, got {_show(v)}")
        if positive and not v > 0:
            self.fail(fld, f"must be positive, got {v}")
        if bound is not None and abs(v) > bound:
            self.fail(fld, f"{v:g} is out of range: |value| at most {bound:g} m (docs/limits.md)")
        return float(v)

    def vector(self, v, fld: str, n: int, positive: bool = False, bound: float | None = None) -> np.ndarray:
        if not isinstance(v, list) or len(v) != n:
            self.fail(fld, f"expected a list of {n} numbers, got {_show(v)}")
        return np.array([self.number(x, f"{fld}[{i}]", positive, bound) for i, x in enumerate(v)])

    def interval(self, v, fld: str, strict: bool = False) -> tuple[float, float]:
        lo, hi = self.vector(v, fld, 2)
        if lo > hi or (strict and lo == hi):
            self.fail(fld, f"empty range [{lo:g}, {hi:g}]: expected [min, max] with min {'<' if strict else '<='} max")
        return (float(lo), float(hi))

    def pose(self, t: dict, fld: str, need_xyz: bool = True) -> np.ndarray:
        if "xyz" not in t and need_xyz:
            self.fail(f"{fld}.xyz", "missing (required)")
        xyz = self.vector(t["xyz"], f"{fld}.xyz", 3, bound=MAX_COORDINATE_M) if "xyz" in t else np.zeros(3)
        rpy = self.vector(t["rpy"], f"{fld}.rpy", 3) if "rpy" in t else np.zeros(3)
        return transform(xyz, rpy)

    def inside_folder(self, rel, fld: str, what: str) -> Path:
        rel = self.string(rel, fld)
        if Path(rel).is_absolute():
            self.fail(fld, f"'{rel}': give a path relative to the problem folder")
        p = self.folder / rel
        if not p.resolve().is_relative_to(self.folder.resolve()):
            self.fail(fld, f"'{rel}': path leaves the problem folder {self.folder}")
        if not p.is_file():
            self.fail(fld, f"'{rel}': {what} not found ({p})")
        return p

    # -- sections ---------------------------------------------------------------------------
    def problem(self, data: dict) -> Problem:
        self.table(data, "", TOP_KEYS, required=("robot", "arena", "start"))
        if "name" in data:
            name = safe_name(self.string(data["name"], "name"), f"{self.file}: name")
        else:
            name = safe_name(self.folder.resolve().name, f"{self.file}: name (none given: the folder's name)")
        desc = self.string(data["description"], "description") if "description" in data else ""
        robot = robot_by_name(self.string(data["robot"], "robot"), where=f"{self.file}: robot")
        if "base" in data:
            robot = self.base_envelope(data["base"], robot)

        a = self.table(data["arena"], "arena", ("x", "y"), required=("x", "y"))
        arena = Arena(self.interval(a["x"], "arena.x", strict=True), self.interval(a["y"], "arena.y", strict=True))
        self.arena_size(arena)
        start = self.region(data["start"], "start", arena, goals=None)

        obstacles = {n: self.obstacle(n, t) for n, t in self.named_tables(data.get("obstacles", {}), "obstacles").items()}
        objects = {}
        for n, t in self.named_tables(data.get("objects", {}), "objects").items():
            if n in obstacles:
                self.fail(f"objects.{n}", f"name '{n}' is already used by obstacles.{n}; names must be unique")
            objects[n] = self.scene_object(n, t, arena)
        self.check_supports(obstacles, objects)
        self.check_tools(objects)

        if "pddl" in data:
            pddl = self.inside_folder(data["pddl"], "pddl", "PDDL problem file")
        else:
            pddl = self.folder / DEFAULT_PDDL if (self.folder / DEFAULT_PDDL).is_file() else None
        actions = self.actions(data["actions"], objects) if "actions" in data else None
        return Problem(name=name, folder=self.folder, scene_file=self.file, robot=robot,
                       scene=Scene(arena, obstacles, objects), start=start, pddl=pddl,
                       actions=actions, description=desc)

    def base_envelope(self, v, robot: RobotModel) -> RobotModel:
        """``[base] z = [min, max]``: the world heights a floating base's frame stays between
        (the flight envelope), which become the robot's ``base_z`` limits."""
        from dataclasses import replace

        t = self.table(v, "base", ("z",), required=("z",))
        if robot.base != "floating":
            self.fail("base.z", f"robot {robot.name!r} has a {robot.base} base: only a floating base has a "
                                "height to keep within limits")
        lo, hi = self.interval(t["z"], "base.z", strict=True)
        if max(abs(lo), abs(hi)) > MAX_COORDINATE_M:
            self.fail("base.z", f"[{lo:g}, {hi:g}] is out of range: |value| at most {MAX_COORDINATE_M:g} m (docs/limits.md)")
        if not lo <= robot.base_height <= hi:
            self.fail("base.z", f"[{lo:g}, {hi:g}] leaves out {robot.base_height:g} m, the height the robot starts at "
                                f"(robot {robot.name!r}: base frame at base_height)")
        limits = {**robot.base_limits, "base_z": (lo - robot.base_height, hi - robot.base_height)}
        return replace(robot, base_limits=limits)

    def arena_size(self, arena: Arena) -> None:
        """At most MAX_ARENA_SIDE_M a side and MAX_GRID_CELLS cells of the base grid."""
        from smmp.actions import GRID_RESOLUTION

        for axis, (lo, hi) in (("x", arena.x), ("y", arena.y)):
            if hi - lo > MAX_ARENA_SIDE_M:
                self.fail(f"arena.{axis}", f"[{lo:g}, {hi:g}] is {hi - lo:g} m wide; at most {MAX_ARENA_SIDE_M:g} m "
                                           "(docs/limits.md)")
        cells = math.ceil((arena.x[1] - arena.x[0]) / GRID_RESOLUTION) * math.ceil((arena.y[1] - arena.y[0])
                                                                                 / GRID_RESOLUTION)
        if cells > MAX_GRID_CELLS:
            self.fail("arena", f"{cells} occupancy-grid cells of {GRID_RESOLUTION:g} m; at most {MAX_GRID_CELLS} "
                               f"(about {math.sqrt(MAX_GRID_CELLS) * GRID_RESOLUTION:.0f} m a side, docs/limits.md)")

    def check_supports(self, obstacles: dict, objects: dict) -> None:
        """A goal's ``support`` names an obstacle or another object."""
        for name, obj in objects.items():
            for goal in obj.goals.values():
                if goal.support is not None and (goal.support == name or
                                                 goal.support not in obstacles and goal.support not in objects):
                    known = ", ".join([*obstacles, *(o for o in objects if o != name)]) or "none"
                    self.fail(f"objects.{name}.goals.{goal.name}.support",
                              f"no obstacle or other object '{goal.support}' (known: {known})")

    def check_tools(self, objects: dict) -> None:
        """A grasp's ``tool`` names another object of kind ``tool`` that has a ``tip``."""
        for name, obj in objects.items():
            for grasp in obj.grasps.values():
                if grasp.tool is None:
                    continue
                tool = objects.get(grasp.tool)
                if tool is None or grasp.tool == name or tool.kind != "tool" or tool.tip is None:
                    known = ", ".join(n for n, o in objects.items() if o.kind == "tool" and o.tip and n != name)
                    self.fail(f"objects.{name}.grasps.{grasp.name}.tool",
                              f"'{grasp.tool}' is not another object of kind 'tool' with a tip "
                              f"(tools with a tip: {known or 'none'})")

    def region(self, v, fld: str, arena: Arena, goals) -> Region:
        t = self.table(v, fld, REGION_KEYS if goals is not None else REGION_KEYS[:3], required=("x", "y"))
        x, y = self.interval(t["x"], f"{fld}.x"), self.interval(t["y"], f"{fld}.y")
        yaw = self.interval(t["yaw"], f"{fld}.yaw") if "yaw" in t else FULL_TURN
        if yaw[1] - yaw[0] > 2 * math.pi + 1e-9 or min(yaw) < -2 * math.pi or max(yaw) > 2 * math.pi:
            self.fail(f"{fld}.yaw", f"[{yaw[0]:g}, {yaw[1]:g}]: expected a range within [-2pi, 2pi], at most 2pi wide")
        for axis, r, b in (("x", x, arena.x), ("y", y, arena.y)):
            if r[0] < b[0] or r[1] > b[1]:
                self.fail(f"{fld}.{axis}", f"[{r[0]:g}, {r[1]:g}] leaves the arena ({axis} in [{b[0]:g}, {b[1]:g}])")
        goal = None
        if "goal" in t:
            goal = self.string(t["goal"], f"{fld}.goal")
            if goal not in goals:
                self.fail(f"{fld}.goal", f"no goal '{goal}' for this object (goals: {', '.join(goals) or 'none'})")
        return Region(x, y, yaw, goal)

    def obstacle(self, name: str, t: dict) -> Obstacle:
        fld = f"obstacles.{name}"
        if "shape" not in t:
            self.fail(f"{fld}.shape", f"missing (required; one of {', '.join(SHAPES)})")
        shape = t["shape"]
        if not isinstance(shape, str) or shape not in SHAPES:
            self.fail(f"{fld}.shape", f"unknown shape {_show(shape)}; allowed: {', '.join(SHAPES)}")
        self.table(t, fld, ("shape", *SHAPES[shape], "xyz", "rpy"), required=(*SHAPES[shape], "xyz"))
        if shape == "box":
            geom = Box(tuple(float(s) for s in self.vector(t["size"], f"{fld}.size", 3, positive=True,
                                                              bound=MAX_COORDINATE_M)))
        elif shape == "sphere":
            geom = Sphere(self.number(t["radius"], f"{fld}.radius", positive=True, bound=MAX_COORDINATE_M))
        else:
            cls = Cylinder if shape == "cylinder" else Capsule
            geom = cls(self.number(t["radius"], f"{fld}.radius", positive=True, bound=MAX_COORDINATE_M),
                       self.number(t["length"], f"{fld}.length", positive=True, bound=MAX_COORDINATE_M))
        return Obstacle(name, geom, self.pose(t, fld))

    def scene_object(self, name: str, t: dict, arena: Arena) -> SceneObject:
        fld = f"objects.{name}"
        self.table(t, fld, OBJECT_KEYS, required=("kind", "urdf", "xyz"))
        kind = t["kind"]
        if kind not in OBJECT_KINDS:
            self.fail(f"{fld}.kind", f"unknown object kind {_show(kind)}; allowed: {', '.join(OBJECT_KINDS)}")
        root = t.get("root", DEFAULT_ROOT[kind])
        if root not in ROOT_CONSTRAINTS:
            self.fail(f"{fld}.root", f"unknown root constraint {_show(root)}; allowed: {', '.join(ROOT_CONSTRAINTS)}")
        urdf = self.inside_folder(t["urdf"], f"{fld}.urdf", "URDF file")
        rel = t["urdf"]
        try:
            tree = load_urdf(urdf, root_dir=self.folder)
            check_meshes(tree)
        except SmmpError as e:
            self.fail(f"{fld}.urdf", str(e))
        moving = [j.name for j in tree.moving_joints()]
        if kind == "articulated" and not moving:
            self.fail(f"{fld}.kind", f"'articulated' but {rel} has no revolute or prismatic joint (use 'rigid')")
        if kind in ("rigid", "tool") and moving:
            self.fail(f"{fld}.kind", f"'{kind}' but {rel} has moving joints {moving} (use 'articulated')")
        pose = self.pose(t, fld)

        given = self.joint_values(t.get("joints", {}), f"{fld}.joints", tree, rel)
        joints = {}
        for j in tree.moving_joints():
            joints[j.name] = given.get(j.name, float(np.clip(0.0, j.lower, j.upper)))

        grasps = {}
        for g, gt in self.named_tables(t.get("grasps", {}), f"{fld}.grasps").items():
            gf = f"{fld}.grasps.{g}"
            self.table(gt, gf, GRASP_KEYS, required=("link", "xyz"))
            link = self.link(gt["link"], f"{gf}.link", tree, rel)
            tool = self.string(gt["tool"], f"{gf}.tool") if "tool" in gt else None
            held_root = gt.get("root")
            if held_root is not None and held_root not in ROOT_CONSTRAINTS:
                self.fail(f"{gf}.root", f"unknown root constraint {_show(held_root)}; allowed: {', '.join(ROOT_CONSTRAINTS)}")
            grasps[g] = Grasp(g, link, self.pose(gt, gf), tool, held_root)

        goals = {g: self.goal(g, gt, f"{fld}.goals.{g}", tree, rel)
                 for g, gt in self.named_tables(t.get("goals", {}), f"{fld}.goals").items()}
        regions = {r: self.region(rt, f"{fld}.regions.{r}", arena, goals)
                   for r, rt in self.named_tables(t.get("regions", {}), f"{fld}.regions").items()}
        tip = None
        if "tip" in t:
            if kind != "tool":
                self.fail(f"{fld}.tip", f"only tools have a tip (this object is {kind!r})")
            tip = self.link(t["tip"], f"{fld}.tip", tree, rel)
        return SceneObject(name, kind, urdf, tree, pose, root, joints, grasps, goals, regions, tip)

    def link(self, v, fld: str, tree: KinematicTree, rel: str) -> str:
        link = self.string(v, fld)
        if link not in tree.links:
            self.fail(fld, f"no link '{link}' in {rel} (links: {', '.join(tree.links)})")
        return link

    def joint_values(self, v, fld: str, tree: KinematicTree, rel: str) -> dict[str, float]:
        if not isinstance(v, dict):
            self.fail(fld, f"expected a table {{joint = value}}, got {_show(v)}")
        out = {}
        for jn, val in v.items():
            jf = f"{fld}.{jn}"
            if jn not in tree.joints:
                movable = ", ".join(j.name for j in tree.moving_joints()) or "none"
                self.fail(jf, f"no joint '{jn}' in {rel} (moving joints: {movable})")
            j = tree.joints[jn]
            if j.type == "fixed":
                self.fail(jf, f"joint '{jn}' in {rel} is fixed; only revolute or prismatic joints take values")
            x = self.number(val, jf)
            if not j.lower - 1e-9 <= x <= j.upper + 1e-9:
                self.fail(jf, f"{x:g} is outside the joint limits [{j.lower:g}, {j.upper:g}] in {rel}")
            out[jn] = x
        return out

    def goal(self, name: str, t: dict, fld: str, tree: KinematicTree, rel: str) -> Goal:
        self.table(t, fld, GOAL_KEYS)
        if ("joints" in t) == ("xyz" in t):
            self.fail(fld, "give either joints = {joint = value} (a joint goal) or xyz [+ rpy] (a pose goal)")
        if "joints" in t:
            for k in ("link", "rpy", "angle_tolerance", "support"):
                if k in t:
                    self.fail(f"{fld}.{k}", "only for pose goals (this goal has joints)")
            joints = self.joint_values(t["joints"], f"{fld}.joints", tree, rel)
            if not joints:
                self.fail(f"{fld}.joints", "empty: name at least one joint")
            tol = self.number(t.get("tolerance", DEFAULT_JOINT_TOLERANCE), f"{fld}.tolerance", positive=True)
            return Goal(name, joints=joints, tolerance=tol)
        link = self.link(t["link"], f"{fld}.link", tree, rel) if "link" in t else tree.root
        tol = self.number(t.get("tolerance", DEFAULT_POSITION_TOLERANCE), f"{fld}.tolerance", positive=True)
        ang = self.number(t.get("angle_tolerance", DEFAULT_ANGLE_TOLERANCE), f"{fld}.angle_tolerance", positive=True)
        if "angle_tolerance" in t and "rpy" not in t:
            self.fail(f"{fld}.angle_tolerance", "needs rpy (without rpy the goal is position only)")
        support = self.string(t["support"], f"{fld}.support") if "support" in t else None
        return Goal(name, tolerance=tol, link=link, pose=self.pose(t, fld), position_only="rpy" not in t,
                    angle_tolerance=ang, support=support)

    def actions(self, v, objects: dict[str, SceneObject]) -> tuple[Action, ...]:
        if not isinstance(v, list):
            self.fail("actions", f"expected a list of strings such as \"pick-akr door handle\", got {_show(v)}")
        return tuple(bind_action(parse_pinned(self.string(s, f"actions[{i}]")), objects,
                                 where=f"{self.file}: actions[{i}]") for i, s in enumerate(v))


def _show(v: Any) -> str:
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return f"a list of {len(v)}" if len(v) > 6 else repr(v)
    if isinstance(v, bool):
        return f"{str(v).lower()} (a boolean)"
    if isinstance(v, str):
        return repr(v)
    return f"{v!r} ({type(v).__name__})"
