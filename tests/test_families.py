"""Scene families: seeded, checked, byte-reproducible problem folders from plugins.

Specification (docs/scene-families.md): every built-in family writes a folder the real loader
accepts; the same seed gives the same bytes; a scene whose task is out of the arm's reach
is re-sampled and a family that only draws such scenes is a one-line error; the reach
envelope bounds the real arm; families are plugins like everything else.
"""

import json
import types
from pathlib import Path

import numpy as np
import pytest

from smmp import cli
from smmp.errors import SmmpError
from smmp.families import SceneDraft, SceneFamily, check_scene, generate, reach_envelope
from smmp.hookspecs import hookimpl
from smmp.kinematics.fk import forward_kinematics
from smmp.problem import load_problem
from smmp.registry import Registry, default_registry, make_plugin_manager
from smmp.robot import mobile_ur5e

from .conftest import run_cli

FAMILIES = ("door", "drawer", "cabinet_door", "pick_place")


def files_of(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("name", FAMILIES)
def test_every_family_writes_loadable_checked_folders(name, tmp_path):
    family = default_registry().family(name)
    for seed in (0, 1, 2):
        g = generate(family, seed, tmp_path / f"{name}-seed-{seed}")
        problem = load_problem(g.folder)
        assert problem.name == f"{name}-seed-{seed}" and problem.pddl is not None
        assert {"scene.toml", "problem.pddl", "README.md"} <= set(files_of(g.folder))
        assert check_scene(problem) == ""
        assert all(o.regions.keys() >= {"reach", "final"} for o in problem.scene.objects.values())


@pytest.mark.parametrize("name", FAMILIES)
def test_the_same_seed_gives_the_same_bytes(name, tmp_path):
    family = default_registry().family(name)
    a = generate(family, 7, tmp_path / "a" / "scene")
    b = generate(family, 7, tmp_path / "b" / "scene")
    assert files_of(a.folder) == files_of(b.folder)
    c = generate(family, 8, tmp_path / "c" / "scene")
    assert files_of(c.folder)["scene.toml"] != files_of(a.folder)["scene.toml"]


def _thaw(v):
    if isinstance(v, types.MappingProxyType | dict):
        return {k: _thaw(x) for k, x in v.items()}
    if isinstance(v, tuple):
        return [_thaw(x) for x in v]
    return v


def _high_handle(rng):
    """The real cabinet door with its grasp target raised 2 m: the handle at 2.8-3.5 m."""
    draft = default_registry().family("cabinet_door").sample(rng)
    scene = _thaw(draft.scene)
    scene["objects"]["cabinet_door"]["grasps"]["handle"]["xyz"] = [0.0, 0.0, 2.0]
    return SceneDraft(scene, draft.files, draft.readme)


def test_the_reasoned_check_rejects_a_handle_out_of_reach(tmp_path):
    g = generate(default_registry().family("cabinet_door"), 0, tmp_path / "ok")
    problem = load_problem(g.folder)
    assert check_scene(problem) == ""
    problem.scene.objects["cabinet_door"].grasps["handle"].pose[2, 3] += 2.0
    reason = check_scene(problem)
    assert "objects.cabinet_door" in reason and "reach" in reason

    family = SceneFamily("high", "handles 3 m up", _high_handle)
    with pytest.raises(SmmpError, match=r"family 'high', seed 3: no valid scene in \d+ samples"):
        generate(family, 3, tmp_path / "high")
    assert not (tmp_path / "high").exists()
    assert not list(tmp_path.glob(".high*"))  # no scratch folders left behind


def test_a_door_out_of_reach_half_way_through_its_swing_is_resampled(tmp_path):
    """Door seed 8's first draft (a 0.86 m door pushed open to 1.23 rad, handle at 1.12 m)
    has its handle in reach closed and open, but not at 1.16 rad: the leaf still blocks the
    base's way through the doorway there, and from behind the wall the handle is too far.
    The check follows the swing, so that draft is rejected and another one drawn."""
    g = generate(default_registry().family("door"), 8, tmp_path / "door-seed-8")
    readme = (g.folder / "README.md").read_text()
    assert "1. objects.door: none of its grasps reachable at the start is within the arm's reach" in readme
    assert "on the way to goal opened (hinge=1.158)" in readme
    assert check_scene(load_problem(g.folder)) == ""  # the draft kept is in reach all the way


def test_the_envelope_bounds_the_real_arm():
    robot = mobile_ur5e()
    env = reach_envelope(robot)
    assert env.shoulder_height == pytest.approx(0.5525)
    assert env.radius == pytest.approx(0.9277, abs=1e-4) and env.wrist_offset == pytest.approx(0.2496)
    rng = np.random.default_rng(0)
    base = robot.base_pose({"base_x": 0.3, "base_y": -0.2, "base_yaw": 0.7})
    shoulder = np.array([0.3, -0.2, env.shoulder_height])
    far = 0.0
    for _ in range(2000):
        q = dict(zip(robot.arm_joints, rng.uniform(-np.pi, np.pi, 6)))
        T = forward_kinematics(robot.tree, q, base)
        assert np.allclose(T["upper_arm_link"][:3, 3], shoulder)
        far = max(far, float(np.linalg.norm(env.wrist_point(T[robot.ee_link]) - shoulder)))
    assert env.radius - 0.05 < far <= env.radius + 1e-9


def test_a_folder_not_written_by_generate_is_not_overwritten(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(SmmpError, match="not written by smmp generate"):
        generate(default_registry().family("door"), 0, tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"


def test_smmp_generate_through_the_cli(tmp_path):
    status, out, err = run_cli("generate", "drawer", "--seed", "4", "--count", "2", "--out", str(tmp_path))
    assert status == 0, err
    assert out.splitlines() == [str(tmp_path / "drawer-seed-4"), str(tmp_path / "drawer-seed-5")]
    assert load_problem(tmp_path / "drawer-seed-5").name == "drawer-seed-5"
    status, out, err = run_cli("generate", "sofa", "--out", str(tmp_path))
    assert status == 2 and out == ""
    assert err.strip().splitlines() == [
        "smmp: error: generate: unknown scene family 'sofa'; allowed: cabinet_door, door, drawer, pick_place"]


def test_compare_on_generated_scenes_writes_the_family_table(tmp_path):
    out = tmp_path / "cmp"
    status, text, err = run_cli("compare", "--problems", "generated:drawer:2", "--methods", "akr", "--trials", "1",
                                "--out", str(out))
    assert status == 0, err
    assert sorted(p.name for p in (out / "problems").iterdir()) == ["drawer-seed-0", "drawer-seed-1"]
    rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert sorted((r["problem"], r["seed"]) for r in rows) == [("drawer-seed-0", 0), ("drawer-seed-1", 0)]
    table = (out / "families.md").read_text()
    assert table.startswith("| family | method | scenes | success |") and "| drawer | akr | 2 |" in table
    assert table.strip() in text
    before = files_of(out / "problems")
    status, _, err = run_cli("compare", "--problems", "generated:drawer:2", "--methods", "akr", "--trials", "1",
                             "--out", str(out))
    assert status == 0 and "resuming: 2 trials" in err
    assert files_of(out / "problems") == before


def test_the_figures_pool_a_family_s_scenes_into_one_problem():
    """Generated scenes are drawn family by family (one panel row per family, not per
    scene); shipped problems keep their own."""
    from smmp.commands.compare import by_family

    rows = [{"problem": "drawer-seed-0", "x": 1}, {"problem": "drawer-seed-1", "x": 2}, {"problem": "door_corridor"}]
    assert by_family(rows, {"drawer-seed-0": "drawer", "drawer-seed-1": "drawer"}) == [
        {"problem": "drawer family", "x": 1}, {"problem": "drawer family", "x": 2}, {"problem": "door_corridor"}]
    assert rows[0]["problem"] == "drawer-seed-0"  # the rows themselves are left as they are


def test_a_bad_generated_spec_is_one_line(tmp_path):
    status, _, err = run_cli("compare", "--problems", "generated:door", "--out", str(tmp_path))
    assert status == 2 and "expected generated:FAMILY:N" in err and len(err.strip().splitlines()) == 1


class _Throwaway:
    @hookimpl
    def smmp_scene_families(self):
        return [SceneFamily("throwaway-room", "test only", _high_handle)]


def test_a_family_plugin_registered_in_process_is_listed(monkeypatch, capsys):
    registry = Registry(make_plugin_manager(plugins=[_Throwaway()]))
    assert registry.family("throwaway-room").plugin and "door" in registry.families
    monkeypatch.setattr("smmp.commands.plugins.default_registry", lambda: registry)
    assert cli.main(["plugins"]) == 0
    line = [s for s in capsys.readouterr().out.splitlines() if "throwaway-room" in s]
    assert line and line[0].startswith("scene_family") and "test only" in line[0]
    assert cli.main(["plugins", "--json"]) == 0
    listed = {f["name"] for f in json.loads(capsys.readouterr().out)["families"]}
    assert {"throwaway-room", "door", "pick_place"} <= listed
