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
        status, stdout, stderr = run_cli("plan", "problems/door_corridor", "--seed", "3", "--quiet",
                                         "--out", str(out / f"{name}.json"))
        runs.append((status, stdout, stderr, json.loads((out / f"{name}.json").read_text())))
    return runs


def test_plan_writes_the_documented_result_fields(door_results):
    status, stdout, _, result = door_results[0]
    for key in ("problem", "method", "seed", "success", "failure_reason", "planning_time_s",
                "base_effort_m", "arm_effort_rad", "steps"):
        assert key in result
    assert result["problem"] == "door_corridor" and result["method"] == "akr" and result["seed"] == 3
    assert [s["action"] for s in result["steps"]][:1] == ["pick-akr(door, handle)"]
    assert result["task_plan"]["source"] == "task_planner"
    for step in result["steps"]:
        assert {"action", "success", "timings", "trajectory"} <= set(step)
        traj = step["trajectory"]
        assert traj is None or len(traj["joint_names"]) == len(traj["waypoints"][0])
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
    status, stdout2, stderr2 = run_cli(*argv)  # nothing left to run
    assert status == 0 and "resuming: 1 trials already" in stderr2
    assert len((out / "trials.jsonl").read_text().splitlines()) == 1


def test_failure_labels_name_the_action_and_the_kind_of_failure():
    from smmp.benchmark import failure_kind

    assert failure_kind("place-akr(door, opened): no solution within 29.0 s (OMPL: x)") == "place-akr: no solution within"
    assert failure_kind("pick-akr(door, handle): collision: base_link vs wall at waypoint 3.20") == "pick-akr: collision"
    assert failure_kind("problems/x/problem.pddl: task planning unsolvable: no plan") == "task planning"
