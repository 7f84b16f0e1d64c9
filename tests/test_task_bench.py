"""The rearrangement generator and ``smmp task-bench``."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from smmp.cli import main
from smmp.commands.task_bench import COLUMNS, depth_reduction, parse_sizes, summarize
from smmp.errors import SmmpError
from smmp.rearrangement import generate, problem_pddl


def test_the_same_seed_gives_the_same_instance_and_another_seed_another():
    assert generate(8, 3, seed=7) == generate(8, 3, seed=7)
    assert problem_pddl(generate(8, 3, 7), "akr") == problem_pddl(generate(8, 3, 7), "akr")
    assert generate(8, 3, seed=7) != generate(8, 3, seed=8)
    assert generate(8, 3, seed=7) != generate(8, 4, seed=7)


@pytest.mark.parametrize("m", [1, 2, 5, 16])
def test_an_instance_puts_m_objects_on_m_plus_1_tables_one_per_table(m):
    for i in range(20):
        inst = generate(m, i, 0)
        assert len(inst.initial) == len(inst.goal) == m
        assert len(set(inst.initial)) == m and len(set(inst.goal)) == m  # one object per table
        assert set(inst.initial) | set(inst.goal) <= set(range(m + 1))
        assert inst.goal != inst.initial  # something has to move
        assert 0 <= inst.base_start <= m


def test_both_domains_describe_the_same_instance():
    inst = generate(3, 0, 0)
    akr, sep = problem_pddl(inst, "akr"), problem_pddl(inst, "separated")
    for b, t in zip(("obj1", "obj2", "obj3"), inst.initial):
        assert f"(on {b} table{t})" in akr and f"(on {b} table{t})" in sep
    assert "base-at" in sep and "reachable" in sep and "base" not in akr.split("(:init")[1]


def test_generator_rejects_a_bad_size():
    with pytest.raises(SmmpError):
        generate(0)
    with pytest.raises(SmmpError):
        parse_sizes("16-2")
    assert parse_sizes("2-4,8") == [2, 3, 4, 8]


def _rows(path: Path) -> list[dict]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_task_bench_writes_csv_rows_and_plots_then_resumes(tmp_path, capsys):
    out = tmp_path / "bench"
    rc = main(["task-bench", "--sizes", "2-3", "--instances", "2", "--out", str(out), "--jobs", "2"])
    assert rc == 0
    rows = _rows(out / "task_bench.csv")
    assert tuple(rows[0]) == COLUMNS
    assert len(rows) == 2 * 2 * 2
    assert {(r["domain"], r["m"], r["instance"]) for r in rows} == {
        (d, str(m), str(i)) for d in ("akr", "separated") for m in (2, 3) for i in (0, 1)}
    assert all(r["solved"] == "1" and r["valid"] == "1" and int(r["plan_length"]) > 0 for r in rows)
    for suffix in (".png", ".pdf"):
        assert (out / f"task_bench{suffix}").stat().st_size > 0
    captured = capsys.readouterr()
    assert "[8/8]" in captured.err  # progress on stderr
    assert "| 3 | akr |" in captured.out and "reduction" in captured.out

    # a partial file (an interrupted run) is completed, finished rows are not run again
    kept = rows[:3]
    with (out / "task_bench.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(kept)
    assert main(["task-bench", "--sizes", "2-3", "--instances", "2", "--out", str(out), "--no-plot"]) == 0
    assert "5 runs to do (3 already" in capsys.readouterr().err
    again = _rows(out / "task_bench.csv")
    assert again[:3] == kept and len(again) == 8
    assert len({(r["domain"], r["m"], r["instance"]) for r in again}) == 8


def test_summary_medians_and_depth_reduction():
    def row(d, m, i, length, gen):
        return {"planner": "p", "domain": d, "m": str(m), "instance": str(i), "seed": "1", "solved": "1",
                "status": "solved", "valid": "1", "plan_length": str(length), "search_time": "0.1",
                "total_time": "0.2", "expanded": "1", "generated": str(gen)}
    rows = [row("akr", 4, 0, 8, 10), row("akr", 4, 1, 10, 30), row("separated", 4, 0, 16, 100),
            row("separated", 4, 1, 40, 300)]
    s = summarize(rows)
    assert s[("akr", 4)]["length"] == 9 and s[("separated", 4)]["generated"] == 200
    assert depth_reduction(rows, 4) == pytest.approx(((1 - 8 / 16) + (1 - 10 / 40)) / 2)
