"""No trial is ever lost: trials.jsonl is repaired on open, rows are written whole, and the
table counts every unique trial once (also when the folder's name is not the scene's)."""

from __future__ import annotations

import json
import os
import re
import shutil

from smmp.benchmark import TRIALS_FILE, append_row, load_rows, repair_trials
from smmp.cli import main
from smmp.locate import find_problem


def _row(seed: int, problem: str = "p", method: str = "m") -> dict:
    return {"version": 1, "problem": problem, "problem_path": "/x", "method": method, "seed": seed,
            "success": True, "failure_kind": "", "failure_reason": "", "planning_time_s": 1.0,
            "base_effort_m": 1.0, "arm_effort_rad": 1.0, "steps": []}


def test_a_torn_last_line_is_moved_aside_and_its_trial_named(tmp_path):
    path = tmp_path / TRIALS_FILE
    whole = "".join(json.dumps(_row(s)) + "\n" for s in (0, 1))
    torn = json.dumps(_row(2))[:90]  # the process died in the middle of the row's write
    path.write_text(whole + torn)
    said = repair_trials(tmp_path)
    assert said == (f"repaired {path}: 1 torn line(s) moved to {path}.torn; p m seed 2 will run again "
                    "(2 trials kept)")
    assert path.read_text() == whole
    assert (tmp_path / f"{TRIALS_FILE}.torn").read_text() == torn + "\n"
    assert repair_trials(tmp_path) == ""  # whole again: nothing to say
    assert [r["seed"] for r in load_rows(tmp_path)] == [0, 1]


def test_a_fragment_glued_to_the_next_row_is_moved_aside_and_duplicates_count_once(tmp_path):
    path = tmp_path / TRIALS_FILE
    glued = json.dumps(_row(1))[:30] + json.dumps(_row(2))  # an old smmp appended onto a fragment
    path.write_text("\n".join([json.dumps(_row(0)), glued, json.dumps(_row(0)), "[1]", "{\"problem\": 3}"]) + "\n")
    said = repair_trials(tmp_path)
    assert "3 torn line(s)" in said and "; p m seed 2 will run again (1 trials kept)" in said
    assert [r["seed"] for r in load_rows(tmp_path)] == [0]


def test_a_row_is_one_write_of_one_whole_line(tmp_path, monkeypatch):
    writes = []
    real = os.write
    monkeypatch.setattr(os, "write", lambda fd, data: writes.append(data) or real(fd, data))
    append_row(tmp_path / TRIALS_FILE, _row(0))
    append_row(tmp_path / TRIALS_FILE, _row(1))
    assert len(writes) == 2 and all(w.endswith(b"\n") and w.count(b"\n") == 1 for w in writes)
    assert len(load_rows(tmp_path)) == 2


def test_compare_repairs_a_torn_line_reruns_its_trial_and_counts_every_trial_once(tmp_path, capsys):
    folder = tmp_path / "my_door"  # the folder's name is not the scene's (door_corridor)
    shutil.copytree(find_problem("door_corridor"), folder)
    scene = folder / "scene.toml"
    scene.write_text(scene.read_text().replace('robot = "mobile_ur5e"', 'robot = "mobile_ur5e"\n'
                                               'actions = ["pick-akr door handle", "place-akr door opened"]', 1))
    out = tmp_path / "cmp"
    argv = ["compare", "--problems", str(folder), "--methods", "akr", "--time-budget", "0.2", "--out", str(out)]
    assert main(argv + ["--trials", "1"]) == 0
    capsys.readouterr()
    path = out / TRIALS_FILE
    line = path.read_text()
    assert line.count("\n") == 1
    # a crash while seed 1's row was being written: half a line, no newline
    row = json.loads(line)
    row["seed"] = 1
    path.write_text(line + json.dumps(row)[: len(line) // 2])

    assert main(argv + ["--trials", "2"]) == 0
    table, err = capsys.readouterr()
    assert (f"repaired {path}: 1 torn line(s) moved to {path}.torn; door_corridor akr seed 1 will run again "
            "(1 trials kept)") in err
    assert "resuming: 1 trials already" in err and "[1/1] door_corridor akr seed 1" in err  # seed 0 not re-run
    assert re.search(r"\| door_corridor \| akr \| 2 \|", table), table
    rows = [json.loads(x) for x in path.read_text().splitlines()]
    assert sorted(r["seed"] for r in rows) == [0, 1]
    assert (out / f"{TRIALS_FILE}.torn").exists()

    assert main(argv + ["--trials", "2"]) == 0  # a third run: nothing to repair, nothing to run
    table, err = capsys.readouterr()
    assert "repaired" not in err and "0 to run" in err
    assert re.search(r"\| door_corridor \| akr \| 2 \|", table), table
