"""Fuzzing: mutated scene, stack and result files end in exit 0, 1 or 2 — never a traceback,
never longer than a set time.

Each example starts from a valid file, applies one to three mutations (delete a key or
item, duplicate one, give a value another type, NaN or infinity, a huge number, a unicode
or script string) and runs what reads that file, in-process: the scene loader and the
start sampler, the stack resolver and every component's factory, ``smmp export``.
An :class:`SmmpError` counts as exit 2; anything else raised fails the example.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import tempfile
import tomllib
from datetime import timedelta
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smmp.cli import main
from smmp.errors import SmmpError
from smmp.locate import find_problem, scene_hash
from smmp.orchestrator import RESULT_VERSION

DOOR = find_problem("door_corridor")
FUZZ = settings(max_examples=40, deadline=timedelta(seconds=10), derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])

RETYPED = ["x", 0, -1, 1.5, True, [], {}, [1, "a"], {"a": 1}]
HUGE = [1e300, -1e300, 10 ** 18, -(10 ** 9), 1e9, 2 ** 62]
NONFINITE = [math.nan, math.inf, -math.inf]
UNICODE = ["é", "名前", "\u202e", "</script><script>", "a b", "", "\x7f"]


def _paths(value, path=()):
    """Every place in nested dicts/lists that holds a value."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield path + (k,)
            yield from _paths(v, path + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield path + (i,)
            yield from _paths(v, path + (i,))


def _parent(doc, path):
    for p in path[:-1]:
        doc = doc[p]
    return doc


@st.composite
def mutated(draw, doc):
    doc = json.loads(json.dumps(doc))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, key = _parent(doc, path), path[-1]
        op = draw(st.sampled_from(["delete", "duplicate", "retype", "nonfinite", "huge", "unicode"]))
        if op == "delete":
            del parent[key]
        elif op == "duplicate":
            if isinstance(parent, list):
                parent.append(json.loads(json.dumps(parent[key])))
            else:
                parent[f"{key}_2"] = json.loads(json.dumps(parent[key]))
        else:
            pool = {"retype": RETYPED, "nonfinite": NONFINITE, "huge": HUGE, "unicode": UNICODE}[op]
            parent[key] = json.loads(json.dumps(draw(st.sampled_from(pool))))  # a copy: the pools stay as they are
    return doc


# -- a small TOML writer for the mutated tables ----------------------------------------------

def _key(k) -> str:
    k = str(k)
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"


def to_toml(d: dict, prefix=()) -> str:
    lines = [f"{_key(k)} = {_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"[{'.'.join(_key(x) for x in prefix + (k,))}]")
            lines.append(to_toml(v, prefix + (k,)))
    return "\n".join(lines)


def exit_status(fn) -> int:
    try:
        out = fn()
    except SmmpError as exc:
        assert "\n" not in str(exc), str(exc)
        return 2
    return out if isinstance(out, int) else 0


SCENE = tomllib.loads((DOOR / "scene.toml").read_text())


@FUZZ
@given(mutated(SCENE))
def test_a_mutated_scene_is_loaded_or_refused_in_one_line(doc):
    from smmp.planner import Planner
    from smmp.problem import load_problem

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "door_corridor"
        shutil.copytree(DOOR, folder)
        (folder / "scene.toml").write_text(to_toml(doc))

        def load():
            problem = load_problem(folder)
            Planner(problem).sample_start(0)

        assert exit_status(load) in (0, 2)


STACK = {"method": "akr", "task_planner": {"timeout": 30.0, "alias": "lama-first"},
         "refiner": {"window": 1, "candidates": 8, "collision_margin": 0.02},
         "initialiser": {"snap_radius": 0.45, "max_yaw_step": 0.5},
         "motion_backend": {"waypoints": 30, "retries": 2, "velocity_weights": [1.0, 0.5, 1.0, 0.5],
                            "trust_region": 0.1, "time_limit": 20.0}}


@FUZZ
@given(mutated(STACK))
def test_a_mutated_stack_resolves_and_builds_or_is_refused_in_one_line(doc):
    from smmp.components import KINDS
    from smmp.registry import default_registry
    from smmp.stack import load_stack_file

    registry = default_registry()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "s.toml"
        path.write_text(to_toml(doc))

        def build():
            stack = load_stack_file(path, registry)
            for kind in KINDS:
                stack.create(registry, kind)

        assert exit_status(build) in (0, 2)


def _result() -> dict:
    names = ["base_x", "base_y", "base_yaw", "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
             "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    home = [0.0, -2.2, 2.0, -1.4, -1.57, 0.0]
    return {"version": RESULT_VERSION, "problem": "door_corridor", "problem_path": str(DOOR),
            "problem_hash": scene_hash(DOOR), "method": "hand", "seed": 0, "start": [-2.0, 0.0, 0.0],
            "success": True, "failure_reason": "", "steps": [
                {"action": "pick-akr(door, handle)", "verb": "pick-akr", "object": "door", "param": "handle",
                 "success": True, "failure_reason": "", "duration_s": 1.0,
                 "trajectory": {"joint_names": names, "waypoints": [[-2.0, 0.0, 0.0, *home], [-1.8, 0.0, 0.1, *home]]}}]}


@FUZZ
@given(mutated(_result()))
def test_a_mutated_result_is_exported_or_refused_in_one_line(doc):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "r.json"
        path.write_text(json.dumps(doc))
        assert exit_status(lambda: main(["export", str(path), "--out", str(Path(tmp) / "t.json")])) in (0, 1, 2)


def test_the_toml_writer_round_trips():
    assert tomllib.loads(to_toml(SCENE)) == SCENE
    assert tomllib.loads(to_toml(STACK)) == STACK


@pytest.mark.parametrize("doc", [_result()])
def test_the_unmutated_result_exports(doc, tmp_path):
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc))
    assert main(["export", str(path), "--out", str(tmp_path / "t.json")]) == 0
