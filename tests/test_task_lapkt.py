"""The ``siw-bfsf`` task planner (LAPKT): stages, timeouts, the authors' problems, availability."""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import pytest

from smmp.cli import main
from smmp.commands.task_bench import run_benchmark, table
from smmp.components import Choice
from smmp.errors import SmmpError
from smmp.rearrangement import domain_file, generate, problem_pddl
from smmp.registry import Registry, make_plugin_manager
from smmp.taskplan import SOLVED, TIMEOUT, UNSOLVABLE, SearchStage, TaskPlanResult, create_task_planner
from smmp_taskplan import plugin as taskplan_plugin
from smmp_taskplan.stats import parse_lapkt_log
from tests.conftest import run_cli
from tests.test_taskplan import AUTHORS_PDDL, needs_reference

DATA = Path(__file__).parent / "data" / "pddl"
HAVE_LAPKT = all(importlib.util.find_spec(m) is not None for m in ("lapkt", "tarski", "clingo"))
needs_lapkt = pytest.mark.skipif(not HAVE_LAPKT, reason="lapkt, tarski or clingo not installed")


@pytest.fixture(scope="module")
def siw():
    return create_task_planner("siw-bfsf")


def _instance(tmp_path, m, index, domain) -> Path:
    path = tmp_path / f"{domain}-m{m}-{index}.pddl"
    path.write_text(problem_pddl(generate(m, index, 0), domain))
    return path


# -- plain data and log parsing ---------------------------------------------------------

def test_stages_round_trip_through_a_dict_and_name_the_solving_stage():
    stages = (SearchStage("SIW+", False, 0.1, 36, 36), SearchStage("BFS(f)", True, 0.2, 20, 96))
    res = TaskPlanResult("solved", actions=[("a", ())], stages=stages, generated=132)
    assert res.solved_by == "BFS(f)"
    assert TaskPlanResult.from_dict(json.loads(json.dumps(res.to_dict()))) == res
    assert TaskPlanResult("timeout", stages=stages).solved_by == ""
    with pytest.raises(ValueError):
        TaskPlanResult("solved", stages=({"name": "SIW+"},))


def test_lapkt_statistics_per_stage_from_a_real_siw_plus_bfsf_log():
    # captured from siw-bfsf on generate(3, 0, 0) in the separated domain: SIW+ fails, BFS(f) solves
    stages = parse_lapkt_log((DATA / "lapkt-siw-bfsf-separated-m3.log").read_text())
    assert stages == [
        {"generated": 36, "expanded": 36, "search_time": 0.000171003, "plan_cost": None},
        {"generated": 96, "expanded": 20, "search_time": 0.000429997, "plan_cost": 16.0},
    ]
    assert parse_lapkt_log("no statistics here") == [
        {"generated": None, "expanded": None, "search_time": None, "plan_cost": None}]


# -- availability -------------------------------------------------------------------------

def test_without_lapkt_the_planner_is_listed_as_unavailable_and_refuses_in_one_line(monkeypatch, capsys):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "lapkt" else real(name, *a))
    reg = Registry(make_plugin_manager(load_entry_points=False, plugins=[taskplan_plugin]))
    comp = reg.component("task_planner", "siw-bfsf")
    assert not comp.available and "lapkt" in comp.unavailable and "pip install" in comp.unavailable
    with pytest.raises(SmmpError, match=r"siw-bfsf' is not available: .*pip install") as err:
        reg.create("task_planner", Choice("siw-bfsf"))
    assert "\n" not in str(err.value)
    assert reg.create("task_planner", Choice("fast-downward")).name == "fast-downward"  # others unaffected

    import smmp.commands.plugins as plugins_cmd
    import smmp.commands.task as task_cmd
    import smmp.registry

    for module in (plugins_cmd, task_cmd, smmp.registry):
        monkeypatch.setattr(module, "default_registry", lambda: reg)
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "siw-bfsf" in out and "UNAVAILABLE: needs the Python package(s) lapkt: pip install" in out
    assert main(["task", str(domain_file("akr")), str(DATA / "unsolvable.pddl"), "--planner", "siw-bfsf"]) == 2
    err_text = capsys.readouterr().err.strip()
    assert err_text.count("\n") == 0 and "not available" in err_text and "pip install" in err_text


@needs_lapkt
def test_the_real_smmp_plugins_lists_siw_bfsf_with_its_parameters():
    rc, out, _ = run_cli("plugins", "--json")
    assert rc == 0
    comp = next(c for c in json.loads(out)["components"] if c["name"] == "siw-bfsf")
    assert comp["available"] is True and comp["kind"] == "task_planner"
    params = {p["name"]: p["default"] for p in comp["params"]}
    assert params["search"] == "siw-bfsf" and params["timeout"] == 60.0
    assert {"bfws", "iw_bound", "max_novelty", "grounding", "validate"} <= set(params)


def test_bad_siw_bfsf_parameters_are_user_errors():
    with pytest.raises(SmmpError, match="not one of"):
        create_task_planner("siw-bfsf", {"search": "astar"})
    if HAVE_LAPKT:
        with pytest.raises(SmmpError, match="iw_bound: search 'bfws' has no such bound"):
            create_task_planner("siw-bfsf", {"search": "bfws", "iw_bound": 2})


# -- solving ------------------------------------------------------------------------------

def _check_authors_result(data: dict, length: int) -> None:
    assert data["status"] == "solved" and data["valid"] is True and data["engine"] == "lapkt siw-bfsf"
    assert data["plan_length"] == len(data["actions"]) == length
    assert data["solved_by"] == "SIW+" and data["stages"][0]["name"] == "SIW+"


@needs_lapkt
@needs_reference
def test_the_authors_serve_and_clean_solves_through_the_real_smmp_task(tmp_path):
    name = "smmp-simulation"  # problem Serve-and-Clean
    rc, out, err = run_cli("task", str(AUTHORS_PDDL / name / "domain.pddl"), str(AUTHORS_PDDL / name / "problem.pddl"),
                           "--planner", "siw-bfsf", "--json")
    assert rc == 0, err
    _check_authors_result(json.loads(out), 12)


@needs_lapkt
@needs_reference
def test_the_authors_serve_tissue_solves_through_smmp_task(capsys):
    name = "smmp-realworld"  # problem serve-tissue
    rc = main(["task", str(AUTHORS_PDDL / name / "domain.pddl"), str(AUTHORS_PDDL / name / "problem.pddl"),
               "--planner", "siw-bfsf", "--json"])
    assert rc == 0
    _check_authors_result(json.loads(capsys.readouterr().out), 4)


@needs_lapkt
def test_stats_per_stage_when_siw_plus_fails_and_bfsf_solves(siw, tmp_path):
    res = siw.solve(domain_file("separated"), _instance(tmp_path, 3, 0, "separated"))
    assert res.status == SOLVED and res.valid is True and res.solved_by == "BFS(f)"
    assert [(st.name, st.solved) for st in res.stages] == [("SIW+", False), ("BFS(f)", True)]
    assert res.generated == sum(st.generated for st in res.stages) > 0
    assert res.expanded == sum(st.expanded for st in res.stages)
    assert res.search_time == pytest.approx(sum(st.search_time for st in res.stages))
    assert any(name == "move-base" for name, _ in res.actions)


@needs_lapkt
def test_a_plan_found_by_siw_plus_has_one_stage_and_is_the_same_every_time(siw, tmp_path):
    problem = _instance(tmp_path, 8, 1, "akr")
    first, second = (siw.solve(domain_file("akr"), problem) for _ in range(2))
    assert first.status == SOLVED and first.valid is True and first.solved_by == "SIW+"
    assert [st.name for st in first.stages] == ["SIW+"]
    assert first.actions == second.actions and first.stages[0].generated == second.stages[0].generated
    assert first.generated == second.generated and first.expanded == second.expanded


@needs_lapkt
@pytest.mark.parametrize("search", ["bfws", "bfsf", "siw", "siw+"])
def test_the_other_lapkt_searches_solve_and_validate(tmp_path, search):
    res = create_task_planner("siw-bfsf", {"search": search}).solve(
        domain_file("separated"), _instance(tmp_path, 8, 0, "separated"))
    assert res.status == SOLVED and res.valid is True and res.plan_length > 0
    assert len(res.stages) == 1 and res.stages[0].solved and res.generated is not None


@needs_lapkt
def test_an_unsolvable_problem_exits_1_with_both_stages_tried(capsys):
    rc = main(["task", str(domain_file("akr")), str(DATA / "unsolvable.pddl"), "--planner", "siw-bfsf"])
    out = capsys.readouterr().out
    assert rc == 1
    assert "status: unsolvable" in out and "stage SIW+: no plan" in out and "stage BFS(f): no plan" in out


@needs_lapkt
def test_malformed_pddl_is_one_line_and_exit_2(capsys):
    rc = main(["task", str(domain_file("akr")), str(DATA / "malformed-problem.pddl"), "--planner", "siw-bfsf"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.count("\n") == 0 and "malformed-problem.pddl: line 6" in err


@needs_lapkt
def test_a_time_limit_stops_the_search_and_is_a_timeout(siw, tmp_path, capsys):
    # BFS(f) needs about 1.5 s of search on this instance; the limit leaves it well under that
    problem = _instance(tmp_path, 16, 0, "separated")
    res = siw.solve(domain_file("separated"), problem, timeout=0.8)
    assert res.status == TIMEOUT and res.actions == () and "time limit of 0.8 s" in res.message
    assert res.total_time < 5
    assert main(["task", str(domain_file("separated")), str(problem), "--planner", "siw-bfsf",
                 "--timeout", "0.8"]) == 3
    assert "status: timeout" in capsys.readouterr().out


@needs_lapkt
def test_task_bench_records_a_timeout_as_an_outcome_and_counts_it(tmp_path, capsys):
    out = tmp_path / "bench"
    csv_path = run_benchmark([16], 1, "siw-bfsf", {}, out, jobs=1, timeout=0.8, domains=("akr", "separated"),
                             log=open(tmp_path / "progress.txt", "w"))
    with csv_path.open(newline="") as f:
        rows = {r["domain"]: r for r in csv.DictReader(f)}
    assert rows["separated"]["status"] == "timeout" and rows["separated"]["solved"] == "0"
    assert rows["akr"]["status"] == "solved" and rows["akr"]["solved_by"] == "SIW+"
    text = table(list(rows.values()), "siw-bfsf")
    assert "| 16 | separated | 0/1 | 1 |" in text and "| 16 | akr | 1/1 | 0 |" in text and "SIW+ 1" in text
