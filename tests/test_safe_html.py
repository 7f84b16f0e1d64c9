"""No page runs a scene's or a result's script: ``</script><script>`` through every string field.

A string field of a scene either is refused where it enters (one line naming the field:
names are restricted to a safe character set) or, when free text is allowed, ends up in
the 3D page escaped for its context. Every string field of a result is either checked by
the result schema / the scene binding, or escaped in the page.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from smmp.errors import SmmpError
from smmp.locate import find_problem
from smmp.problem import load_problem
from smmp.resultfile import validate_result

PAYLOAD = "</script><script>alert(1)</script><!--"
DOOR = find_problem("door_corridor")


def assert_safe(page: str) -> None:
    assert page.lower().count("<script") == 2  # meshcat's viewer and ours, nothing else
    assert page.lower().count("</script") == 2
    assert "<script>alert(1)" not in page and "<!--" not in page  # only escaped forms of the payload


def _edit(folder: Path, old: str, new: str, file: str = "scene.toml") -> None:
    p = folder / file
    text = p.read_text()
    assert old in text, (file, old)
    p.write_text(text.replace(old, new, 1))


# (file, text to replace, replacement): every string field of door_corridor's scene and URDF
SCENE_FIELDS = [
    ("scene.toml", 'name = "door_corridor"', f'name = "{PAYLOAD}"'),
    ("scene.toml", 'robot = "mobile_ur5e"', f'robot = "{PAYLOAD}"'),
    ("scene.toml", "[obstacles.wall_south]", f'[obstacles."{PAYLOAD}"]'),
    ("scene.toml", 'shape = "box"', f'shape = "{PAYLOAD}"'),
    ("scene.toml", "[objects.door]", f'[objects."{PAYLOAD}"]'),
    ("scene.toml", 'kind = "articulated"', f'kind = "{PAYLOAD}"'),
    ("scene.toml", 'urdf = "objects/door.urdf"', f'urdf = "{PAYLOAD}"'),
    ("scene.toml", 'root = "fixed"', f'root = "{PAYLOAD}"'),
    ("scene.toml", "[objects.door.grasps.handle]", f'[objects.door.grasps."{PAYLOAD}"]'),
    ("scene.toml", 'link = "handle"', f'link = "{PAYLOAD}"'),
    ("scene.toml", "[objects.door.goals.opened]", f'[objects.door.goals."{PAYLOAD}"]'),
    ("scene.toml", "joints = { hinge = 1.5 }", f'joints = {{ "{PAYLOAD}" = 1.5 }}'),
    ("scene.toml", 'robot = "mobile_ur5e"', f'robot = "mobile_ur5e"\npddl = "{PAYLOAD}"'),
    ("scene.toml", 'robot = "mobile_ur5e"', f'robot = "mobile_ur5e"\nactions = ["{PAYLOAD}"]'),
    ("objects/door.urdf", 'link name="handle"', 'link name="&lt;/script&gt;&lt;script&gt;alert(1)"'),
    ("objects/door.urdf", 'joint name="hinge"', 'joint name="&lt;/script&gt;&lt;script&gt;alert(1)"'),
]


@pytest.mark.parametrize("file, old, new", SCENE_FIELDS, ids=[f"scene{i}" for i in range(len(SCENE_FIELDS))])
def test_a_script_in_a_scene_name_field_is_refused_where_it_enters(tmp_path, file, old, new):
    folder = tmp_path / "door_corridor"
    shutil.copytree(DOOR, folder)
    _edit(folder, old, new, file)
    with pytest.raises(SmmpError) as info:
        load_problem(folder)
    assert "\n" not in str(info.value) and str(info.value).startswith(str(folder))


def _strings(value, path=()):
    """(path, string) of every string in nested dicts/lists."""
    if isinstance(value, str):
        yield path, value
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _strings(v, path + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _strings(v, path + (i,))


def _set(doc, path, value):
    for p in path[:-1]:
        doc = doc[p]
    doc[path[-1]] = value


#: Result fields the schema or the scene binding checks (a script there is refused).
CHECKED = {"problem", "problem_hash", "verb", "object", "param", "joint_names"}


def test_every_string_field_of_a_result_and_free_text_of_a_scene_is_escaped_in_the_page(planned, tmp_path):
    from smmp.replay import replay
    from smmp.viewer3d import write_html

    where = "r.json"
    result = json.loads(planned("door_corridor").read_text())
    injected, refused = 0, 0
    doc = json.loads(json.dumps(result))
    for path, _ in list(_strings(result)):
        if CHECKED & {p for p in path if isinstance(p, str)}:
            trial = json.loads(json.dumps(result))
            _set(trial, path, PAYLOAD)
            with pytest.raises(SmmpError) as info:
                problem = load_problem(DOOR)
                replay(problem, validate_result(trial, where), where=where)
            assert "\n" not in str(info.value)
            refused += 1
        else:
            _set(doc, path, PAYLOAD)
            injected += 1
    assert injected >= 10 and refused >= 6, (injected, refused)
    folder = tmp_path / "door_corridor"  # free text of a scene is accepted: the description
    shutil.copytree(DOOR, folder)
    _edit(folder, 'description = "', f'description = "{PAYLOAD}')
    page = write_html(load_problem(folder), validate_result(doc, where), tmp_path / "p.html", where=where)
    assert_safe(page.read_text())
