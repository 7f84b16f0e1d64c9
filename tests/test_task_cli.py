"""``smmp task`` through the real entry point and through smmp.cli.main."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from smmp.cli import main
from smmp.taskplan import domain_path

DATA = Path(__file__).parent / "data" / "pddl"
# The authors' PDDL files (GitHub zyjiao4728/AKR-PDDL, MIT) are test inputs we do not ship:
# point SMMP_AUTHORS_PDDL at a checkout of them to run these tests (docs/task-planning.md).
AUTHORS_PDDL = Path(os.environ.get("SMMP_AUTHORS_PDDL", "/nonexistent"))


def _smmp() -> list[str]:
    exe = Path(sys.executable).with_name("smmp")
    return [str(exe)] if exe.exists() else [shutil.which("smmp") or "smmp"]


@pytest.mark.parametrize("task", ["smmp-realworld", "smmp-simulation"])  # serve-tissue, serve-and-clean
def test_the_installed_command_solves_the_authors_household_problems(tmp_path, task):
    if not AUTHORS_PDDL.is_dir():
        pytest.skip("authors' PDDL files not available")
    proc = subprocess.run(_smmp() + ["task", str(AUTHORS_PDDL / task / "domain.pddl"),
                                     str(AUTHORS_PDDL / task / "problem.pddl"), "--json"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["status"] == "solved" and data["valid"] is True and data["plan_length"] == len(data["actions"])
    assert list(tmp_path.iterdir()) == []  # nothing written into the caller's directory


def test_a_solved_task_prints_the_plan_and_statistics(capsys):
    rc = main(["task", str(domain_path("akr")), str(DATA / "akr-household.pddl")])
    out = capsys.readouterr().out
    assert rc == 0
    assert "plan (" in out and "valid" in out and "pick-akr(robot, drink, drink-grasp, in-fridge)" in out
    assert "expanded:" in out and "generated:" in out and "search time:" in out


def test_malformed_pddl_is_one_line_with_file_and_line_and_exit_2(capsys):
    rc = main(["task", str(domain_path("rearrange-akr")), str(DATA / "malformed-problem.pddl")])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert err.count("\n") == 0 and "malformed-problem.pddl: line 6, col 1: Expected ')'" in err


def test_an_unsolvable_task_exits_1(capsys):
    rc = main(["task", str(domain_path("rearrange-akr")), str(DATA / "unsolvable.pddl"), "--json"])
    assert rc == 1
    assert json.loads(capsys.readouterr().out)["status"] == "unsolvable"


def test_a_timeout_exits_3(tmp_path, capsys):
    from smmp.rearrangement import generate, problem_pddl

    hard = tmp_path / "hard.pddl"
    hard.write_text(problem_pddl(generate(14, 0, 0), "separated"))
    rc = main(["task", str(domain_path("rearrange-separated")), str(hard), "--timeout", "1",
               "--param", "alias=seq-opt-lmcut"])
    assert rc == 3
    assert "status: timeout" in capsys.readouterr().out


def test_bad_planner_parameters_are_user_errors(capsys):
    args = ["task", str(domain_path("akr")), str(DATA / "akr-household.pddl")]
    assert main(args + ["--planner", "nope"]) == 2
    assert main(args + ["--param", "validate=maybe"]) == 2
    assert main(args + ["--param", "alias"]) == 2
    err = capsys.readouterr().err
    assert "unknown task_planner 'nope'" in err and "expected bool" in err and "KEY=VALUE" in err
