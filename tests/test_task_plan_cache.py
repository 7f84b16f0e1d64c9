"""Identical task-planning inputs are searched once: in the process always, across
processes when ``$SMMP_TASK_PLAN_CACHE`` names a folder (docs/task-planning.md)."""

from __future__ import annotations

import json

import pytest

import smmp.taskplan as taskplan
from smmp.planner import Planner
from tests.conftest import run_cli


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv(taskplan.CACHE_DIR_ENV, str(tmp_path / "plans"))
    monkeypatch.setattr(taskplan, "_CACHE", {})  # as in a fresh process
    return tmp_path / "plans"


def test_a_plan_kept_on_disk_is_reused_by_a_fresh_process_and_a_damaged_entry_is_searched_again(cache_dir, monkeypatch):
    first = Planner("kitchen_drawer").task_plan()
    assert first.record["cached"] == ""  # searched
    (entry,) = cache_dir.glob("*.json")
    monkeypatch.setattr(taskplan, "_CACHE", {})
    second = Planner("kitchen_drawer").task_plan()
    assert second.record["cached"] == "disk" and second.actions == first.actions
    assert Planner("kitchen_drawer").task_plan().record["cached"] == "memory"

    entry.write_text('{"format": 1, "key": "')  # torn write
    monkeypatch.setattr(taskplan, "_CACHE", {})
    third = Planner("kitchen_drawer").task_plan()
    assert third.record["cached"] == "" and third.actions == first.actions
    assert json.loads(entry.read_text())["result"]["status"] == "solved"  # rewritten


def test_a_cache_entry_of_other_inputs_is_not_taken(cache_dir, monkeypatch):
    """An entry is found by its content address only: a file renamed to another problem's
    key (or edited by hand) is a miss, not that problem's plan."""
    Planner("kitchen_drawer").task_plan()
    (entry,) = cache_dir.glob("*.json")
    door = Planner("door_corridor")
    key = taskplan.plan_key(taskplan.domain_path("akr"), door.problem.pddl, "fast-downward",
                            door.stack.choices["task_planner"].params)
    entry.rename(cache_dir / f"{key}.json")
    monkeypatch.setattr(taskplan, "_CACHE", {})
    task = door.task_plan()
    assert task.record["cached"] == "" and {a.object for a in task.actions} == {"door"}


def test_smmp_plan_in_a_new_process_takes_the_plan_from_the_cache_folder(tmp_path):
    env = {taskplan.CACHE_DIR_ENV: str(tmp_path / "plans")}
    records = []
    for k in range(2):
        out = tmp_path / f"r{k}.json"
        status, _, err = run_cli("plan", "kitchen_drawer", "--quiet", "--out", str(out), env=env)
        assert status == 0, err
        records.append(json.loads(out.read_text())["task_plan"])
    assert [r["cached"] for r in records] == ["", "disk"]
    assert records[0]["plan"] == records[1]["plan"]


def test_an_unusable_cache_folder_is_one_line_naming_the_variable(tmp_path):
    not_a_folder = tmp_path / "plans"
    not_a_folder.write_text("")
    status, _, err = run_cli("plan", "kitchen_drawer", "--quiet", env={taskplan.CACHE_DIR_ENV: str(not_a_folder)})
    assert status == 2
    assert err.strip().count("\n") == 0 and taskplan.CACHE_DIR_ENV in err and "Traceback" not in err
