"""End to end through the real CLI: plan a shipped problem, compare, resume."""

import json

import pytest

from .conftest import run_cli

TIMING_KEYS = {"planning_time_s", "timings", "time_s", "sqp_time_s", "time", "search_time_s", "total_time"}


def strip_timings(obj):
    if isinstance(obj, dict):
        return {k: strip_timings(v) for k, v in obj.items() if k not in TIMING_KEYS and not k.endswith("_time_s")}
    if isinstance(obj, list):
        return [strip_timings(v) for v in obj]
    return obj


@pytest.fixture(scope="module")
def door_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    runs = []
    for name in ("a", "b"):
        status, stdout, stderr = run_cli("plan", "door_corridor", "--seed", "3", "--quiet",
                                         "--out", str(out / f"{name}.json"))
        runs.append((status, stdout, stderr, json.loads((out / f"{name}.json").read_text())))
    return runs


def test_plan_writes_the_documented_result_fields(door_results):
    status, stdout, _, result = door_results[0]
    for key in ("version", "problem", "problem_path", "problem_hash", "method", "seed", "success", "failure",
                "failure_kind", "failure_reason", "planning_time_s", "base_effort_m", "arm_effort_rad", "steps"):
        assert key in result
    assert result["problem_hash"].startswith("sha256:") and result["problem_path"].endswith("door_corridor")
    assert result["problem"] == "door_corridor" and result["method"] == "akr" and result["seed"] == 3
    assert [s["action"] for s in result["steps"]][:1] == ["pick-akr(door, handle)"]
    assert result["task_plan"]["source"] == "task_planner"
    for step in result["steps"]:
        assert {"action", "verb", "object", "param", "success", "failure", "timings", "trajectory"} <= set(step)
        traj = step["trajectory"]
        assert traj is None or len(traj["joint_names"]) == len(traj["waypoints"][0])
        assert not step["success"] or step["duration_s"] > 0  # timed within the joint limits
    assert status == (0 if result["success"] else 1)
    assert "door_corridor [akr] seed 3" in stdout


def test_same_seed_same_result_apart_from_timings(door_results):
    a, b = door_results[0][3], door_results[1][3]
    assert strip_timings(a) == strip_timings(b)


def test_compare_keeps_trials_on_disk_and_resumes(tmp_path):
    out = tmp_path / "cmp"
    argv = ("compare", "--problems", "door_corridor", "--methods", "akr", "--trials", "1", "--out", str(out))
    status, stdout, stderr = run_cli(*argv)
    assert status == 0, stderr
    rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert len(rows) == 1 and rows[0]["method"] == "akr" and "steps" in rows[0]
    assert (out / "results" / "door_corridor" / "akr" / "seed-0.json").exists()
    for name in ("summary.csv", "summary.md", "comparison.png", "comparison.pdf", "cumulative_success.png"):
        assert (out / name).exists(), name
    assert "| door_corridor | akr | 1 |" in stdout
    # the table says what budget its numbers had, and how to run at the paper's
    assert "1 seeded start(s) per problem, 10 s per action for every method" in stdout
    assert (out / "summary.md").read_text().startswith("1 seeded start(s) per problem, 10 s per action")
    assert stdout.rstrip().endswith("smmp compare --problems door_corridor --methods akr --trials 50 --time-budget 300 "
                                    "--out results/compare-paper")
    status, stdout2, stderr2 = run_cli(*argv)  # nothing left to run
    assert status == 0 and "resuming: 1 trials already" in stderr2
    assert len((out / "trials.jsonl").read_text().splitlines()) == 1


def test_plan_show_and_compare_work_from_an_empty_folder(tmp_path):
    """Problems are found by name and results replay from anywhere (the shipped problems
    are installed with the package)."""
    status, stdout, stderr = run_cli("plan", "door_corridor", "--quiet", "--out", "r.json", cwd=tmp_path)
    assert status in (0, 1), stderr
    assert "result written to r.json" in stdout
    status, stdout, stderr = run_cli("show", "r.json", cwd=tmp_path)
    assert status == 0, stderr
    assert (tmp_path / "r.png").exists() and (tmp_path / "r.html").exists()
    status, stdout, stderr = run_cli("compare", "--problems", "kitchen_drawer", "--methods", "akr", "--trials", "1",
                                     cwd=tmp_path)
    assert status == 0, stderr
    assert (tmp_path / "results" / "compare" / "trials.jsonl").exists()


def test_plan_without_out_says_no_result_was_written(tmp_path):
    status, stdout, _ = run_cli("plan", "stick_tool_1", "--quiet", "--time-budget", "0.01", cwd=tmp_path)
    assert status == 1 and "no result file written" in stdout


def test_show_refuses_a_result_whose_scene_changed(tmp_path):
    import shutil

    from smmp.locate import find_problem

    folder = tmp_path / "door"
    shutil.copytree(find_problem("door_corridor"), folder)
    scene = folder / "scene.toml"
    scene.write_text(scene.read_text().replace('name = "door_corridor"', 'name = "my_door"'))
    status, _, stderr = run_cli("plan", str(folder), "--quiet", "--time-budget", "0.01", "--out", "r.json",
                                cwd=tmp_path)
    assert status == 1, stderr
    scene.write_text(scene.read_text() + "\n# edited\n")
    status, _, stderr = run_cli("show", "r.json", cwd=tmp_path)
    assert status == 2 and "has changed since this result was planned" in stderr and "--problem" in stderr
    shutil.rmtree(folder)
    status, _, stderr = run_cli("show", "r.json", cwd=tmp_path)
    assert status == 2 and "no longer exists" in stderr and "--problem" in stderr


def test_the_summary_counts_failures_by_kind_never_by_text():
    from smmp.benchmark import summarise

    rows = [{"problem": "p", "method": "m", "success": False, "planning_time_s": 1.0, "base_effort_m": 0.0,
             "arm_effort_rad": 0.0, "failure_kind": "place-akr: collision", "failure_reason": "anything at all"},
            {"problem": "p", "method": "m", "success": False, "planning_time_s": 1.0, "base_effort_m": 0.0,
             "arm_effort_rad": 0.0, "failure_kind": "place-akr: collision", "failure_reason": "other words"}]
    assert summarise(rows)[0]["failures"] == "place-akr: collision x2"
