"""Formats researchers use: trials.csv, confidence intervals in the summary, and an SQLite
database in the layout of OMPL's benchmark tools (Planner Arena)."""

from __future__ import annotations

import csv
import json
import math
import sqlite3

import pytest

from smmp.benchmark import SUMMARY_FIELDS, TRIAL_FIELDS, summarise
from smmp.cli import main
from smmp.motion import Failure
from smmp.ompldb import RUN_COLUMNS, STATUS, write_ompl_db
from smmp.stats import bootstrap_median_interval, wilson_interval

from .test_trial_failures import FAST


@pytest.mark.parametrize("k, n, low, high", [
    (0, 10, 0.0, 0.2775), (5, 10, 0.2366, 0.7634), (10, 10, 0.7225, 1.0), (1, 1, 0.2065, 1.0), (49, 50, 0.8950, 0.9965),
])
def test_wilson_interval_matches_the_formula(k, n, low, high):
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=1e-4) and hi == pytest.approx(high, abs=1e-4)


def test_the_bootstrap_interval_of_a_median_is_seeded_and_sensible():
    times = [1.0, 1.2, 1.3, 1.9, 2.5, 7.0, 9.0]
    a = bootstrap_median_interval(times)
    assert a == bootstrap_median_interval(times)  # the same every time
    assert a[0] <= 1.9 <= a[1] and a[0] >= 1.0 and a[1] <= 9.0 and a[0] < a[1]
    assert bootstrap_median_interval([3.0, 3.0]) == (3.0, 3.0)
    assert all(math.isnan(v) for v in bootstrap_median_interval([]) + wilson_interval(0, 0))


def _rows():
    def row(method, seed, success, failure=None, t=1.0):
        return {"problem": "p", "method": method, "seed": seed, "success": success, "failure": failure,
                "failure_kind": f"place-akr: {failure}" if failure else "", "planning_time_s": t,
                "base_effort_m": 1.0, "arm_effort_rad": 2.0, "actions": ["a", "b"], "step_success": [True, success],
                "config": {"hash": f"sha256:{method}"}, "problem_hash": "sha256:x", "fallbacks": []}

    return [row("m", 0, True), row("m", 1, False, "collision", 3.0), row("m", 2, True, t=2.0),
            row("n", 0, False, "crash", 0.5), row("n", 1, True)]


def test_the_summary_carries_both_intervals():
    s = {x["method"]: x for x in summarise(_rows())}["m"]
    assert (s["success_ci_low"], s["success_ci_high"]) == pytest.approx(wilson_interval(2, 3))
    assert (s["time_median_ci_low"], s["time_median_ci_high"]) == bootstrap_median_interval([1.0, 3.0, 2.0])
    assert set(SUMMARY_FIELDS) <= set(s)


def test_the_ompl_database_has_the_tables_of_ompls_benchmark_tools(tmp_path):
    db = write_ompl_db(tmp_path / "b.db", _rows(), {"m": {"name": "m"}}, 30.0, "smmp 0.1.0")
    con = sqlite3.connect(db)
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"experiments", "plannerConfigs", "runs", "progress", "enums"} <= tables
    views = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='view'")}
    assert views == {"bestPlannerConfigsPerExperiment", "bestPlannerConfigs"}
    assert con.execute("SELECT name, timelimit, runcount, version FROM experiments").fetchall() == [
        ("p", 30.0, 3, "smmp 0.1.0")]
    assert sorted(r[0] for r in con.execute("SELECT name FROM plannerConfigs")) == ["m", "n"]
    cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
    assert cols == ["id", "experimentid", "plannerid", *(n for n, _ in RUN_COLUMNS)]
    runs = con.execute("SELECT plannerConfigs.name, solved, time, status FROM runs JOIN plannerConfigs "
                       "ON plannerConfigs.id = runs.plannerid ORDER BY runs.id").fetchall()
    crash = STATUS.index(Failure.CRASH.value)
    assert runs == [("m", 1, 1.0, 0), ("m", 0, 3.0, STATUS.index("collision")), ("m", 1, 2.0, 0),
                    ("n", 0, 0.5, crash), ("n", 1, 1.0, 0)]
    assert con.execute("SELECT description FROM enums WHERE name = 'status' AND value = ?", (crash,)).fetchone() == (
        "crash",)
    assert con.execute("SELECT COUNT(*) FROM progress").fetchone() == (0,)
    best = con.execute("SELECT plannerConfigs.name FROM bestPlannerConfigs JOIN plannerConfigs "
                       "ON plannerConfigs.id = plannerid").fetchall()
    assert best[0] == ("m",)  # 2/3 solved beats 1/2


def test_compare_writes_trials_csv_and_the_ompl_database(tmp_path, capsys):
    stack = tmp_path / "fast.toml"
    stack.write_text(FAST)
    out, db = tmp_path / "cmp", tmp_path / "arena" / "smmp.db"
    assert main(["compare", "--problems", "rigid_pick_place", "--methods", "none", "--stack", str(stack),
                 "--trials", "2", "--time-budget", "5", "--out", str(out), "--ompl-db", str(db)]) == 0
    table = capsys.readouterr()[0]
    assert "| success [95% CI] | time median (s) [95% CI] |" in table
    rows = sorted((json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()),
                  key=lambda r: r["seed"])
    with open(out / "trials.csv", newline="") as fh:
        lines = list(csv.DictReader(fh))
    assert list(lines[0]) == TRIAL_FIELDS and [int(x["seed"]) for x in lines] == [0, 1]
    assert [x["success"] == "True" for x in lines] == [r["success"] for r in rows]
    assert lines[0]["config"] == rows[0]["config"]["hash"] and lines[0]["actions"].count(";") == 1
    con = sqlite3.connect(db)
    assert con.execute("SELECT COUNT(*) FROM experiments").fetchone() == (1,)
    assert con.execute("SELECT COUNT(*) FROM plannerConfigs").fetchone() == (1,)
    assert con.execute("SELECT COUNT(*) FROM runs").fetchone() == (2,)
    assert con.execute("SELECT SUM(solved) FROM runs").fetchone()[0] == sum(r["success"] for r in rows)
    settings = json.loads(con.execute("SELECT settings FROM plannerConfigs").fetchone()[0])
    assert settings["stack"]["motion_backend"]["max_iterations"] == 1


def test_an_unwritable_ompl_db_is_refused_before_any_trial(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    status = main(["compare", "--problems", "rigid_pick_place", "--ompl-db", str(tmp_path / "file" / "b.db"),
                   "--out", str(tmp_path / "cmp")])
    assert status == 2 and "--ompl-db" in capsys.readouterr()[1]
    assert not (tmp_path / "cmp" / "trials.jsonl").exists()
