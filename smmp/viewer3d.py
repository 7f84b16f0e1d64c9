"""A 3D replay of a plan as one self-contained HTML page, on meshcat's WebGL viewer.

Why meshcat: it is maintained (pinocchio's and Drake's viewer), its browser client (three.js
with orbit/pan/zoom, an animation player with play/pause, a time scrubber and speed control)
ships as one minified script inside the Python package, and a scene is a list of plain
commands (objects, transforms, an animation) that the client replays. So the page needs no
server and no network: the script and the commands are inlined. We pack the commands with
meshcat's own lowering and msgpack, as meshcat's static export does, but without starting
its server; the few lines of page script around the viewer (action label, timeline bar,
``#t=SECONDS`` to open paused at a moment) are ours.

What is drawn is the planner's own collision model: for every action the AKR rebuilt by
:mod:`smmp.replay`, every coal geometry at its placement (boxes, spheres, cylinders,
capsules, convex hulls of meshes), keyed by owner so that a link or object part keeps one
scene node across actions. Times are the TOPP-RA timing of each action (``smmp.timing``),
so the replay runs in robot time. Also: the base path on the floor (one colour per action),
the grasp targets (red) and the object goal states (green ghosts).
"""

from __future__ import annotations

import base64
import html as html_lib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from smmp.outputs import write_atomic
from smmp.world import object_link_poses

ROOT = "/meshcat/smmp"
KEY_DT = 0.05  # s between animation keyframes (three.js interpolates between them)
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
           "#bcbd22", "#17becf")  # one per action, as matplotlib's default cycle in the figures


@dataclass(frozen=True)
class Segment:
    """One action on the replay's clock: ``[start, end]`` seconds."""

    action: str
    start: float
    end: float
    success: bool


def _import_meshcat() -> None:
    """Import meshcat once, quietly: its package imports its ZMQ server module, which warns
    about a deprecated pyzmq API we never use."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat  # noqa: F401


def _hex(colour: str) -> int:
    return int(colour.lstrip("#"), 16)


# -- shapes -----------------------------------------------------------------------------

def _revolve(profile: np.ndarray, n: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh of a profile ``(r, z)`` (top to bottom) turned about the z axis."""
    ang = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    verts = np.array([[r * np.cos(a), r * np.sin(a), z] for r, z in profile for a in ang])
    faces = []
    for i in range(len(profile) - 1):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            faces += [[a, a + n, b], [b, a + n, b + n]]
    return verts, np.array(faces)


def _capsule(radius: float, half: float) -> tuple[np.ndarray, np.ndarray]:
    th = np.linspace(0.0, np.pi / 2, 5)
    top = [(radius * np.sin(t), half + radius * np.cos(t)) for t in th]
    bottom = [(radius * np.cos(t), -half - radius * np.sin(t)) for t in th]
    return _revolve(np.array(top + bottom))


def _cylinder(radius: float, half: float) -> tuple[np.ndarray, np.ndarray]:
    return _revolve(np.array([(0.0, half), (radius, half), (radius, -half), (0.0, -half)]))


def shape_geometry(shape):
    """The meshcat geometry of a coal shape, in the shape's own frame (z along axes)."""
    _import_meshcat()
    import coal
    from meshcat import geometry as g
    from scipy.spatial import ConvexHull

    if isinstance(shape, coal.Box):
        return g.Box(list(2 * np.asarray(shape.halfSide, dtype=float)))
    if isinstance(shape, coal.Sphere):
        return g.Sphere(float(shape.radius))
    if isinstance(shape, coal.Capsule):
        return g.TriangularMeshGeometry(*_capsule(float(shape.radius), float(shape.halfLength)))
    if isinstance(shape, coal.Cylinder):
        return g.TriangularMeshGeometry(*_cylinder(float(shape.radius), float(shape.halfLength)))
    if isinstance(shape, coal.ConvexBase):
        pts = np.array([np.asarray(shape.points(i)) for i in range(shape.num_points)], dtype=float)
        return g.TriangularMeshGeometry(pts, ConvexHull(pts).simplices)
    raise TypeError(f"no drawing for collision shape {type(shape).__name__}")


# -- scene ------------------------------------------------------------------------------

def geometry_keys(step, robot_links) -> list[str]:
    """A scene-node name per geometry of ``step``'s compiled model, stable across actions:
    ``robot/<link>/<k>``, ``objects/<object>/<link>/<k>`` (moving or static), ``obstacles/<name>``."""
    compiled = step.compiled
    statics = set(compiled.static_names)
    seen: dict[str, int] = {}
    keys = []
    for owner in compiled.geom_owner:
        if owner in statics:
            keys.append(f"objects/{owner}" if "/" in owner else f"obstacles/{owner}")
            continue
        k = seen.get(owner, 0)
        seen[owner] = k + 1
        keys.append(f"robot/{owner}/{k}" if owner in robot_links else f"objects/{step.spec.object}/{owner}/{k}")
    return keys


def _placements(compiled, q) -> list[np.ndarray]:
    pin.updateGeometryPlacements(compiled.model, compiled.data, compiled.geom_model, compiled.geom_data,
                                 np.asarray(q, dtype=float))
    return [M.homogeneous for M in compiled.geom_data.oMg]


def _material(key: str):
    from meshcat import geometry as g

    if key.startswith("robot/"):
        return g.MeshLambertMaterial(color=0x4a7fb5)
    if key.startswith("objects/"):
        return g.MeshLambertMaterial(color=0xc58b4c)
    return g.MeshLambertMaterial(color=0x9a9a9a, opacity=0.25)


class _Frame:
    """What ``meshcat.animation.Animation.at_frame`` needs of a visualizer: a root path."""

    def __init__(self):
        from meshcat.path import Path as MPath

        self.path = MPath(("meshcat",))


def build_commands(problem, timed: list, segments: list[Segment]) -> list[dict]:
    """meshcat commands (lowered dicts) of the whole replay; ``timed``: (ReplayedStep, TimedTrajectory)."""
    _import_meshcat()
    from meshcat import geometry as g
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation, SetObject, SetProperty, SetTransform
    from meshcat.path import Path as MPath

    def path(name: str) -> MPath:
        return MPath(tuple(f"{ROOT}/{name}".strip("/").split("/")))

    robot_links = set(problem.robot.tree.links)
    cmds: list[dict] = []
    anim = Animation(default_framerate=1)  # keyframe "frames" are seconds
    rig = _Frame()
    drawn: set[str] = set()
    for (step, tt), seg in zip(timed, segments):
        compiled = step.compiled
        keys = geometry_keys(step, robot_links)
        moving = [g_.parentJoint != 0 for g_ in compiled.geom_model.geometryObjects]
        for key, gobj in zip(keys, compiled.geom_model.geometryObjects):
            if key not in drawn:
                drawn.add(key)
                cmds.append(SetObject(shape_geometry(gobj.geometry), _material(key), path(f"scene/{key}")).lower())
        t_keys = np.unique(np.append(np.arange(0.0, tt.duration, KEY_DT), tt.duration))
        Q = np.array([np.interp(t_keys, tt.times, tt.positions[:, j]) for j in range(len(tt.joint_names))]).T
        for n, (t, q) in enumerate(zip(t_keys, Q)):
            poses = _placements(compiled, q)
            ends = n == 0 or n == len(t_keys) - 1
            for key, pose, mov in zip(keys, poses, moving):
                if mov or ends:
                    with anim.at_frame(rig, seg.start + t) as f:
                        f[f"smmp/scene/{key}"].set_transform(pose)
        base = [compiled.joint_index(j) for j in ("base_x", "base_y") if j in compiled.joint_names]
        if len(base) == 2:
            xy = tt.positions[:, base]
            pts = np.column_stack([xy, np.full(len(xy), 0.01)]).T.astype(np.float32)
            colour = _hex(COLOURS[step.index % len(COLOURS)])
            cmds.append(SetObject(g.Line(g.PointsGeometry(pts), g.LineBasicMaterial(color=colour, linewidth=3)),
                                  path=path(f"paths/{step.index}")).lower())
        cmds += _markers(problem, step, path)
    cmds.append(SetAnimation(anim, play=True, repetitions=1_000_000).lower())
    # the base path's centre at the origin (whole metres, so the grid still marks world
    # metres): the camera orbits there, from behind and above the start
    xy = np.vstack([tt.positions[:, [step.compiled.joint_index("base_x"), step.compiled.joint_index("base_y")]]
                    for step, tt in timed if "base_x" in step.compiled.joint_names] or [np.zeros((1, 2))])
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    centre = np.round((lo + hi) / 2)
    shift = np.eye(4)
    shift[:2, 3] = -centre
    cmds.append(SetTransform(shift, path("")).lower())
    span = max(float(np.max(hi - lo)), 3.0)
    eye = np.array([-0.25, -0.55, 0.95]) * span  # world offset from the centre (z up)
    cmds.append(SetProperty("position", [float(eye[0]), float(eye[2]), float(-eye[1])],
                            MPath(("Cameras", "default", "rotated", "<object>"))).lower())
    cmds.append(SetProperty("visible", False, MPath(("Axes",))).lower())
    return cmds


def _markers(problem, step, path) -> list[dict]:
    """Grasp target (red sphere, approach line) of a pick; goal ghost (green) of a place."""
    from meshcat import geometry as g
    from meshcat.commands import SetObject, SetTransform

    out = []
    spec, goal = step.spec, step.problem.goal
    if spec.verb == "pick-akr":
        T = np.asarray(goal.pose, dtype=float)
        name = f"markers/{step.index}_grasp"
        out.append(SetObject(g.Sphere(0.025), g.MeshLambertMaterial(color=0xd62728), path(name)).lower())
        out.append(SetTransform(T, path(name)).lower())
        approach = np.array([T[:3, 3] - 0.15 * T[:3, 2], T[:3, 3]], dtype=np.float32).T
        out.append(SetObject(g.Line(g.PointsGeometry(approach), g.LineBasicMaterial(color=0xd62728)),
                             path=path(f"{name}_approach")).lower())
        return out
    obj = problem.object(spec.object)
    goal_spec = obj.goals[spec.param]
    if goal_spec.kind == "pose":
        name = f"markers/{step.index}_goal"
        out.append(SetObject(g.Sphere(0.04), g.MeshLambertMaterial(color=0x2ca02c, opacity=0.6), path(name)).lower())
        out.append(SetTransform(np.asarray(goal_spec.pose, dtype=float), path(name)).lower())
        return out
    world = step.world.copy()
    world.object_joints[spec.object].update(goal_spec.joints)
    poses = object_link_poses(problem, world, spec.object)
    green = g.MeshLambertMaterial(color=0x2ca02c, opacity=0.3)
    from smmp.kinematics.compile import _coal_shape  # the planner's own shape conversion

    for link, lk in obj.tree.links.items():
        for k, geom in enumerate(lk.geometries):
            name = f"markers/{step.index}_goal/{link}/{k}"
            out.append(SetObject(shape_geometry(_coal_shape(geom.shape)), green, path(name)).lower())
            out.append(SetTransform(poses[link] @ geom.origin, path(name)).lower())
    return out


# -- page -------------------------------------------------------------------------------

_SCRIPT_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028", "\u2029": "\\u2029"}


def _script_json(value) -> str:
    """JSON safe inside a ``<script>`` element: no ``<``, ``>`` or ``&`` appears literally
    (so neither ``</script>`` nor ``<!--`` can change how the page is parsed), and the
    line separators JavaScript once refused in strings are escaped too."""
    text = json.dumps(value)
    return "".join(_SCRIPT_ESCAPES.get(ch, ch) for ch in text)


def page(commands: list[dict], segments: list[Segment], title: str) -> str:
    """The HTML page: meshcat's client inlined, the packed commands, our small overlay."""
    _import_meshcat()
    import meshcat
    import umsgpack

    viewer_js = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
    if "</script" in viewer_js.lower():  # would end our inline script early
        raise RuntimeError("meshcat's main.min.js contains '</script'; it cannot be inlined")
    packed = [base64.b64encode(umsgpack.packb(c, force_float_precision="single")).decode("ascii") for c in commands]
    meta = {"title": title, "segments": [{"action": s.action, "start": s.start, "end": s.end, "ok": s.success,
                                          "colour": COLOURS[i % len(COLOURS)]} for i, s in enumerate(segments)]}
    return _PAGE.format(title=html_lib.escape(title), viewer=viewer_js, commands=_script_json(packed),
                        meta=_script_json(meta))


def write_html(problem, result: dict, path: Path, where: str = "result") -> Path:
    """``path``: the 3D replay of ``result`` (every action with a trajectory, in robot time)."""
    from smmp.export import timed_steps

    steps = timed_steps(problem, result, where=where, failed=True)
    segments, t = [], 0.0
    for s in steps:
        segments.append(Segment(s.step.action, t, t + s.timed.duration, s.step.success))
        t += s.timed.duration
    status = "success" if result.get("success") else f"failed: {result.get('failure_reason', '')}"
    title = f"{result['problem']} [{result.get('method', '?')}] seed {result.get('seed')}: {status}"
    timed = [(s.step, s.timed) for s in steps]
    return write_atomic(path, page(build_commands(problem, timed, segments), segments, title))


_PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{margin: 0; font-family: sans-serif;}}
#meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}
#smmp-bar {{position: absolute; left: 0; right: 0; bottom: 0; padding: 6px 12px; background: rgba(255,255,255,.85);}}
#smmp-title {{position: absolute; left: 12px; top: 8px; font-size: 14px; background: rgba(255,255,255,.8); padding: 2px 6px;}}
#smmp-label {{font-weight: bold;}} #smmp-lanes {{display: flex; height: 8px; margin: 4px 0;}}
#smmp-slider {{width: 100%;}}
</style></head>
<body><div id="meshcat-pane"></div>
<div id="smmp-title"></div>
<div id="smmp-bar"><span id="smmp-label"></span> <span id="smmp-time"></span>
<div id="smmp-lanes"></div><input id="smmp-slider" type="range" min="0" step="0.01" value="0"></div>
<script>{viewer}</script>
<script>
var SMMP_COMMANDS = {commands};
var SMMP = {meta};
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
for (const b64 of SMMP_COMMANDS) {{
  const bin = atob(b64), bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
(function () {{
  const anim = viewer.animator, segs = SMMP.segments, total = segs.length ? segs[segs.length - 1].end : 0;
  const slider = document.getElementById("smmp-slider"), label = document.getElementById("smmp-label");
  const clock = document.getElementById("smmp-time"), lanes = document.getElementById("smmp-lanes");
  document.getElementById("smmp-title").textContent = SMMP.title;
  slider.max = total;
  for (const s of segs) {{
    const d = document.createElement("div");
    d.style.flex = String(Math.max(s.end - s.start, 1e-3)); d.style.background = s.colour; d.title = s.action;
    lanes.appendChild(d);
  }}
  function seek(t) {{ anim.pause(); anim.seek(t); anim.display_progress(t); }}
  slider.addEventListener("input", () => seek(+slider.value));
  const m = /[#&]t=([0-9.]+)/.exec(location.hash);
  if (m) seek(Math.min(+m[1], total));
  function show() {{
    const t = anim.time;
    let cur = segs.find(s => t <= s.end) || segs[segs.length - 1];
    label.textContent = cur ? (cur.action + (cur.ok ? "" : "  (failed)")) : "";
    clock.textContent = "t = " + t.toFixed(2) + " / " + total.toFixed(2) + " s";
    if (document.activeElement !== slider) slider.value = t;
    requestAnimationFrame(show);
  }}
  show();
}})();
</script></body></html>
"""
