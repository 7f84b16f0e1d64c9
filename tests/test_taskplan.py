"""Task planning through the registered planners: results, statistics, errors, isolation."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

from smmp.errors import SmmpError
from smmp.rearrangement import domain_file, generate, problem_pddl
from smmp.taskplan import SOLVED, TIMEOUT, UNSOLVABLE, TaskPlanResult, create_task_planner, domain_path

DATA = Path(__file__).parent / "data" / "pddl"
# The authors' PDDL files (GitHub zyjiao4728/AKR-PDDL, MIT) are test inputs we do not ship:
# point SMMP_AUTHORS_PDDL at a checkout of them to run these tests (docs/task-planning.md).
AUTHORS_PDDL = Path(os.environ.get("SMMP_AUTHORS_PDDL", "/nonexistent"))
needs_reference = pytest.mark.skipif(not AUTHORS_PDDL.is_dir(), reason="authors' PDDL files not available")


@pytest.fixture(scope="module")
def fd():
    return create_task_planner("fast-downward")


# -- plain data --------------------------------------------------------------------------

def test_result_counts_actions_and_round_trips_through_a_dict():
    res = TaskPlanResult("solved", actions=[("pick-akr", ["robot", "door", "handle", "closed"]),
                                            ("place-akr", ("robot", "door", "opened"))],
                         engine="x", search_time=0.1, expanded=3, generated=7, valid=True, log="log text")
    assert res.plan_length == 2 and res.solved
    assert res.actions[0] == ("pick-akr", ("robot", "door", "handle", "closed"))
    assert res.plan_lines() == ["pick-akr(robot, door, handle, closed)", "place-akr(robot, door, opened)"]
    data = res.to_dict()
    assert data["plan_length"] == 2 and "log" not in data
    back = TaskPlanResult.from_dict(res.to_dict(with_log=True))
    assert back == res


def test_result_rejects_an_unknown_status():
    with pytest.raises(ValueError):
        TaskPlanResult("done")


def test_an_unknown_planner_or_parameter_is_a_user_error():
    with pytest.raises(SmmpError, match="unknown task_planner 'nope'"):
        create_task_planner("nope")
    with pytest.raises(SmmpError, match="unknown parameter"):
        create_task_planner("fast-downward", {"heuristic": "ff"})
    with pytest.raises(SmmpError, match="not one of"):
        create_task_planner("fast-downward", {"grounding": "sometimes"})


def test_bundled_domains_are_found_by_name():
    for name in ("akr", "separated", "rearrange-akr", "rearrange-separated"):
        assert domain_path(name).is_file()
    with pytest.raises(SmmpError, match="no such bundled domain"):
        domain_path("blocksworld")


# -- solving -------------------------------------------------------------------------------

def test_fast_downward_solves_and_validates_a_rearrangement(fd, tmp_path):
    problem = tmp_path / "akr-m4.pddl"
    problem.write_text(problem_pddl(generate(4, 0, 0), "akr"))
    res = fd.solve(domain_file("akr"), problem, timeout=30)
    assert res.status == SOLVED and res.valid is True
    assert res.plan_length == len(res.actions) > 0
    assert all(name in ("pick-akr", "place-akr") for name, _ in res.actions)
    assert res.expanded is not None and res.generated is not None and res.search_time is not None


def test_our_household_task_solves_in_the_akr_domain(fd):
    res = fd.solve(domain_path("akr"), DATA / "akr-household.pddl")
    assert res.status == SOLVED and res.valid is True
    verbs = {name for name, _ in res.actions}
    assert verbs <= {"goto-akr", "pick-akr", "place-akr"}
    assert ("pick-akr", ("robot", "trash", "trash-push", "under-bed")) in res.actions  # with the broom


def test_our_kitchen_task_solves_in_the_separated_domain(fd):
    res = fd.solve(domain_path("separated"), DATA / "separated-kitchen.pddl")
    assert res.status == SOLVED and res.valid is True
    assert any(name == "move-base" for name, _ in res.actions)


def test_an_unsolvable_problem_is_reported_as_unsolvable(fd):
    res = fd.solve(domain_path("rearrange-akr"), DATA / "unsolvable.pddl")
    assert res.status == UNSOLVABLE and res.actions == () and res.valid is None


def test_a_time_limit_is_reported_as_a_timeout(tmp_path):
    hard = tmp_path / "hard.pddl"
    hard.write_text(problem_pddl(generate(14, 0, 0), "separated"))
    optimal = create_task_planner("fast-downward", {"alias": "seq-opt-lmcut"})
    res = optimal.solve(domain_file("separated"), hard, timeout=1.0)
    assert res.status == TIMEOUT and res.actions == ()


@needs_reference
@pytest.mark.parametrize("name", ["smmp-simulation", "smmp-realworld"])
def test_the_authors_household_problems_solve_with_valid_plans(fd, name):
    res = fd.solve(AUTHORS_PDDL / name / "domain.pddl", AUTHORS_PDDL / name / "problem.pddl", timeout=120)
    assert res.status == SOLVED and res.valid is True and res.plan_length > 0
    assert any(":derived-predicates" in n for n in res.notes)
    assert any("UP grounder" in n for n in res.notes)  # disjunctions + equalities: grounded in UP first


def test_parallel_calls_do_not_clash_and_leave_the_cwd_alone(fd, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    files = []
    for i in range(4):
        path = tmp_path / f"p{i}.pddl"
        path.write_text(problem_pddl(generate(3 + i, i, 1), "separated"))
        files.append(path)
    results: dict[int, TaskPlanResult] = {}

    def work(i):
        results[i] = fd.solve(domain_file("separated"), files[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(results[i].status == SOLVED and results[i].valid for i in range(4))
    # each plan moves the blocks of its own instance (obj1..obj(3+i))
    for i in range(4):
        moved = {p[1] for name, p in results[i].actions if name == "pick"}
        assert moved <= {f"obj{k + 1}" for k in range(3 + i)}
    assert os.getcwd() == str(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f.name for f in files)  # no output.sas here


def test_enhsp_when_installed_solves_too():
    from smmp.registry import default_registry

    if "enhsp" not in default_registry().components["task_planner"]:
        pytest.skip("ENHSP (up-enhsp + Java) not installed")
    res = create_task_planner("enhsp").solve(domain_path("separated"), DATA / "separated-kitchen.pddl")
    assert res.status == SOLVED and res.valid is True and res.expanded is not None
