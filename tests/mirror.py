"""Mirror a problem folder in the plane y = 0: the same scene of the other hand.

Positions get y -> -y; orientations R -> M R M with M = diag(1, -1, 1) (rpy: roll and yaw
change sign); a joint axis is a pseudovector, so it becomes -M a (a revolute z hinge turns
the other way, so the same joint value opens the mirrored door the mirrored way); a base
region's y interval and yaw interval flip. Nothing else changes.
"""

from __future__ import annotations

import shutil
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

from smmp.families import toml_text


def _flip_xyz(v):
    return [v[0], -v[1], v[2]]


def _flip_rpy(v):
    return [-v[0], v[1], -v[2]]


def _flip_interval(v):
    return sorted([-v[1], -v[0]])


def _flip_pose_table(t: dict) -> None:
    if "xyz" in t:
        t["xyz"] = _flip_xyz(t["xyz"])
    if "rpy" in t:
        t["rpy"] = _flip_rpy(t["rpy"])


def _flip_region(t: dict) -> None:
    for key in ("y", "yaw"):
        if key in t:
            t[key] = _flip_interval(t[key])


def _mirror_scene(data: dict) -> dict:
    data["arena"]["y"] = _flip_interval(data["arena"]["y"])
    _flip_region(data["start"])
    for ob in data.get("obstacles", {}).values():
        _flip_pose_table(ob)
    for obj in data.get("objects", {}).values():
        _flip_pose_table(obj)
        for table in ("grasps", "goals"):
            for entry in obj.get(table, {}).values():
                _flip_pose_table(entry)
        for region in obj.get("regions", {}).values():
            _flip_region(region)
    return data


def _numbers(text: str) -> list[float]:
    return [float(x) for x in text.split()]


def _text(v) -> str:
    return " ".join(f"{x:.9g}" for x in v)


def _mirror_urdf(path: Path) -> None:
    tree = ET.parse(path)
    for origin in tree.iter("origin"):
        if "xyz" in origin.attrib:
            origin.set("xyz", _text(_flip_xyz(_numbers(origin.get("xyz")))))
        if "rpy" in origin.attrib:
            origin.set("rpy", _text(_flip_rpy(_numbers(origin.get("rpy")))))
    for joint in tree.iter("joint"):
        axis = joint.find("axis")
        if axis is None:
            continue
        a = _numbers(axis.get("xyz"))
        if joint.get("type") in ("revolute", "continuous"):
            axis.set("xyz", _text([-a[0], a[1], -a[2]]))  # -M a: a pseudovector
        else:
            axis.set("xyz", _text(_flip_xyz(a)))
    tree.write(path)


def mirror_problem(folder: Path, out: Path, name: str | None = None) -> Path:
    """Write the mirror image of problem ``folder`` to ``out``; returns ``out``."""
    shutil.copytree(folder, out)
    scene = out / "scene.toml"
    data = _mirror_scene(tomllib.loads(scene.read_text()))
    data["name"] = name or f"{data['name']}_mirrored"
    scene.write_text(toml_text(data))
    for urdf in out.rglob("*.urdf"):
        _mirror_urdf(urdf)
    return out
