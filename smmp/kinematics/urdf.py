"""URDF import into a :class:`KinematicTree`.

Only what planning needs is read: links with their ``<collision>`` geometry (box, cylinder,
sphere, capsule, mesh with scale), joints of type fixed / revolute / continuous / prismatic
with origin, axis and limits. Visuals, inertials, materials, ``<mimic>``, dynamics and
transmissions are ignored (mimic joints are imported as independent joints).

Decisions a user should know:

- ``continuous`` joints become ``revolute`` with limits [-pi, pi] (every orientation once;
  planners and optimisers need finite bounds) and the URDF velocity, if any.
- revolute / prismatic joints need a ``<limit>`` element (as the URDF spec says); missing
  ``lower`` / ``upper`` default to 0, a missing ``velocity`` to infinity.
- the axis defaults to (1, 0, 0) (URDF spec) and is normalised; a zero axis is an error.
- mesh ``filename`` is resolved relative to the URDF file; ``package://pkg/rest`` is looked
  up as ``<dir>/pkg/rest`` for the URDF's directory and its ancestors up to ``root_dir``
  (or as ``<dir>/rest`` when ``<dir>`` itself is named ``pkg``). Nothing may resolve outside
  ``root_dir`` (default: the URDF's directory), after following symlinks.
- joints are stored parent-first in depth-first order from the root (children in file
  order), so ``tree.joints`` order is a valid build order for pinocchio.

Every malformed input raises :class:`SmmpError` with one line naming the file and element.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

import numpy as np

from smmp.errors import SmmpError
from smmp.kinematics.se3 import transform
from smmp.limits import SAFE_NAME, SAFE_NAME_TEXT
from smmp.kinematics.tree import Box, Capsule, Cylinder, Geometry, Joint, KinematicTree, Link, Mesh, Sphere

SUPPORTED_JOINT_TYPES = ("fixed", "revolute", "continuous", "prismatic")


def load_urdf(path, root_dir=None) -> KinematicTree:
    """Read and parse a URDF file; meshes must lie inside ``root_dir`` (default: its folder)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SmmpError(f"{path}: URDF file not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SmmpError(f"{path}: cannot read URDF file ({e})") from None
    return parse_urdf(text, str(path), path.parent, root_dir)


def parse_urdf(text: str, source: str, base_dir, root_dir=None) -> KinematicTree:
    """Parse URDF ``text``; ``source`` names it in errors, ``base_dir`` anchors mesh paths."""
    return _Parser(source, Path(base_dir), root_dir).parse(text)


class _Parser:
    def __init__(self, source: str, base_dir: Path, root_dir):
        self.source = source
        self.base_dir = base_dir
        self.root_dir = Path(root_dir) if root_dir is not None else base_dir
        self.lines: dict[int, int] = {}  # id(element) -> source line

    # -- errors ---------------------------------------------------------------------------
    def fail(self, elem, what: str):
        line = self.lines.get(id(elem)) if elem is not None else None
        at = f" (line {line})" if line else ""
        raise SmmpError(f"{self.source}: {what}{at}")

    def safe(self, elem, what: str, name: str) -> None:
        """Names end up in pages, paths and PDDL: only :data:`SAFE_NAME` characters."""
        if not SAFE_NAME.fullmatch(name) or len(name) > 200:
            shown = repr(name) if len(name) <= 40 else repr(name[:40]) + "..."
            self.fail(elem, f"<{what} name={shown}>: bad name: use {SAFE_NAME_TEXT}")

    # -- XML with line numbers -------------------------------------------------------------
    def read_xml(self, text: str) -> ET.Element:
        builder = ET.TreeBuilder()
        parser = expat.ParserCreate()
        keep = []  # hold elements so ids stay unique

        def start(tag, attrs):
            e = builder.start(tag, attrs)
            keep.append(e)
            self.lines[id(e)] = parser.CurrentLineNumber

        parser.StartElementHandler = start
        parser.EndElementHandler = builder.end
        parser.CharacterDataHandler = builder.data
        try:
            parser.Parse(text, True)
        except expat.ExpatError as e:
            raise SmmpError(
                f"{self.source}: XML syntax error at line {e.lineno}, column {e.offset + 1}: "
                f"{expat.ErrorString(e.code)}"
            ) from None
        self._keep = keep
        return builder.close()

    # -- attribute helpers -----------------------------------------------------------------
    def numbers(self, elem, attr: str, where: str, n: int | tuple[int, ...], default=None):
        raw = elem.get(attr) if elem is not None else None
        if raw is None:
            if default is None:
                self.fail(elem, f"{where}: missing attribute '{attr}'")
            return np.array(default, dtype=float)
        counts = (n,) if isinstance(n, int) else n
        try:
            vals = [float(v) for v in raw.split()]
        except ValueError:
            self.fail(elem, f"{where} {attr}='{raw}': not a number")
        if len(vals) not in counts or not all(math.isfinite(v) for v in vals):
            want = " or ".join(str(c) for c in counts)
            self.fail(elem, f"{where} {attr}='{raw}': expected {want} finite number(s)")
        return np.array(vals, dtype=float)

    def number(self, elem, attr: str, where: str, default=None, positive=False) -> float:
        v = float(self.numbers(elem, attr, where, 1, None if default is None else [default])[0])
        if positive and not v > 0:
            self.fail(elem, f"{where} {attr}='{elem.get(attr)}': must be positive")
        return v

    def origin(self, parent, where: str) -> np.ndarray:
        o = parent.find("origin")
        if o is None:
            return np.eye(4)
        w = f"{where} <origin>"
        return transform(self.numbers(o, "xyz", w, 3, [0, 0, 0]), self.numbers(o, "rpy", w, 3, [0, 0, 0]))

    # -- main ------------------------------------------------------------------------------
    def parse(self, text: str) -> KinematicTree:
        robot = self.read_xml(text)
        if robot.tag != "robot":
            self.fail(robot, f"root element is <{robot.tag}>, expected <robot>")
        links: dict[str, Link] = {}
        for le in robot.findall("link"):
            name = le.get("name")
            if not name:
                self.fail(le, "<link>: missing attribute 'name'")
            self.safe(le, "link", name)
            if name in links:
                self.fail(le, f"link '{name}': defined twice")
            links[name] = self.link(le, name)
        if not links:
            self.fail(robot, "<robot>: no <link> elements")
        joints: dict[str, Joint] = {}
        parent_of: dict[str, Joint] = {}
        for je in robot.findall("joint"):
            j = self.joint(je, links)
            if j.name in joints:
                self.fail(je, f"joint '{j.name}': defined twice")
            if j.child in parent_of:
                self.fail(
                    je,
                    f"joint '{j.name}': link '{j.child}' already has parent joint "
                    f"'{parent_of[j.child].name}' (a link may have one parent; loops are not allowed)",
                )
            joints[j.name] = j
            parent_of[j.child] = j
        roots = [n for n in links if n not in parent_of]
        if len(roots) != 1:
            what = "no root link (every link has a parent: loop)" if not roots else (
                f"several root links {roots[:5]} (links without a parent joint); expected one"
            )
            self.fail(robot, f"<robot name='{robot.get('name', '')}'>: {what}")
        tree = KinematicTree(name=robot.get("name") or Path(self.source).stem, root=roots[0])
        for link in links.values():
            tree.add_link(link)
        children: dict[str, list[Joint]] = {}
        for j in joints.values():
            children.setdefault(j.parent, []).append(j)
        self._insert_preorder(tree, roots[0], children)
        if len(tree.joints) != len(joints):
            lost = next(j for j in joints.values() if j.name not in tree.joints)
            self.fail(None, f"joint '{lost.name}': part of a loop not connected to root '{roots[0]}'")
        return tree

    @staticmethod
    def _insert_preorder(tree: KinematicTree, root: str, children: dict[str, list[Joint]]):
        """Depth-first, parent-first, children in file order."""
        stack = list(reversed(children.get(root, [])))
        while stack:
            j = stack.pop()
            tree.add_joint(j)
            stack.extend(reversed(children.get(j.child, [])))

    def link(self, le, name: str) -> Link:
        link = Link(name=name)
        for i, ce in enumerate(le.findall("collision")):
            where = f"link '{name}' <collision>"
            ge = ce.find("geometry")
            if ge is None or len(ge) != 1:
                self.fail(ce, f"{where}: needs one <geometry> with exactly one shape")
            shape = self.shape(ge[0], f"link '{name}' <{ge[0].tag}>")
            link.geometries.append(Geometry(shape, self.origin(ce, where), ce.get("name", "")))
        return link

    def shape(self, se, where: str):
        tag = se.tag
        if tag == "box":
            size = self.numbers(se, "size", where, 3)
            if not np.all(size > 0):
                self.fail(se, f"{where} size='{se.get('size')}': must be positive")
            return Box(tuple(float(v) for v in size))
        if tag == "sphere":
            return Sphere(self.number(se, "radius", where, positive=True))
        if tag in ("cylinder", "capsule"):
            r = self.number(se, "radius", where, positive=True)
            length = self.number(se, "length", where)
            if length < 0:
                self.fail(se, f"{where} length='{se.get('length')}': must not be negative")
            return (Cylinder if tag == "cylinder" else Capsule)(r, length)
        if tag == "mesh":
            fn = se.get("filename")
            if not fn:
                self.fail(se, f"{where}: missing attribute 'filename'")
            scale = self.numbers(se, "scale", where, (1, 3), [1.0, 1.0, 1.0])
            if scale.size == 1:
                scale = np.repeat(scale, 3)
            if np.any(scale == 0):
                self.fail(se, f"{where} scale='{se.get('scale')}': must not be zero")
            return Mesh(self.mesh_path(se, fn, where), tuple(float(v) for v in scale))
        self.fail(se, f"{where}: unknown geometry (expected box, cylinder, sphere, capsule or mesh)")

    def mesh_path(self, se, fn: str, where: str) -> Path:
        root = self.root_dir.resolve()
        if fn.startswith("file://"):
            candidates = [Path(fn[len("file://"):])]
        elif fn.startswith("package://"):
            pkg, _, rest = fn[len("package://"):].partition("/")
            candidates = []
            d = self.base_dir.resolve()
            while True:
                if d.name == pkg:
                    candidates.append(d / rest)
                candidates.append(d / pkg / rest)
                if d == root or d.parent == d or not d.is_relative_to(root):
                    break
                d = d.parent
        else:
            candidates = [self.base_dir / fn]
        for c in candidates:
            p = c.resolve()
            if not p.is_relative_to(root):
                self.fail(se, f"{where} filename='{fn}': resolves outside the problem folder {root}")
            if p.is_file():
                return p
        self.fail(se, f"{where} filename='{fn}': mesh file not found ({candidates[0]})")

    def joint(self, je, links) -> Joint:
        name = je.get("name")
        if not name:
            self.fail(je, "<joint>: missing attribute 'name'")
        self.safe(je, "joint", name)
        where = f"joint '{name}'"
        jtype = je.get("type")
        if jtype not in SUPPORTED_JOINT_TYPES:
            self.fail(je, f"{where} type='{jtype}': unknown joint type (supported: {', '.join(SUPPORTED_JOINT_TYPES)})")
        ends = {}
        for tag in ("parent", "child"):
            e = je.find(tag)
            link = e.get("link") if e is not None else None
            if not link:
                self.fail(je, f"{where}: missing <{tag} link=...>")
            if link not in links:
                self.fail(e, f"{where} <{tag} link='{link}'>: no such link")
            ends[tag] = link
        if ends["parent"] == ends["child"]:
            self.fail(je, f"{where}: parent and child are the same link '{ends['child']}'")
        joint = Joint(name, "revolute" if jtype == "continuous" else jtype, ends["parent"], ends["child"],
                      origin=self.origin(je, where))
        if jtype == "fixed":
            return joint
        ae = je.find("axis")
        axis = self.numbers(ae, "xyz", f"{where} <axis>", 3, [1, 0, 0]) if ae is not None else np.array([1.0, 0, 0])
        norm = np.linalg.norm(axis)
        if norm < 1e-12:
            self.fail(ae, f"{where} <axis xyz='{ae.get('xyz')}'>: zero axis")
        joint.axis = axis / norm
        le = je.find("limit")
        lw = f"{where} <limit>"
        if jtype == "continuous":
            joint.lower, joint.upper = -math.pi, math.pi
            if le is not None and le.get("velocity") is not None:
                joint.velocity = self.number(le, "velocity", lw, positive=True)
            return joint
        if le is None:
            self.fail(je, f"{where}: a {jtype} joint needs a <limit lower upper velocity> element")
        joint.lower = self.number(le, "lower", lw, default=0.0)
        joint.upper = self.number(le, "upper", lw, default=0.0)
        if joint.lower > joint.upper:
            self.fail(le, f"{where} <limit lower='{le.get('lower')}' upper='{le.get('upper')}'>: lower > upper")
        if le.get("velocity") is not None:
            joint.velocity = self.number(le, "velocity", lw, positive=True)
        return joint
