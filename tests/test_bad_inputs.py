"""Our own corpus of bad inputs: stack files, CLI values, PDDL and result files.

Each case is one command run in-process (``smmp.cli.main``) and the fragment its one-line
error must contain; every case must end with exit status 2 and exactly one line on stderr,
``smmp: error: ...`` (no traceback). Malformed problem folders are the other half of the
corpus: ``tests/data/bad_problems`` (test_problem_errors.py). Unsolvable tasks end with
exit 1 and say why (the last tests here).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from smmp.cli import main
from smmp.locate import find_problem, scene_hash
from smmp.orchestrator import RESULT_VERSION

DOOR = find_problem("door_corridor")
DATA = Path(__file__).parent / "data"
PDDL = DATA / "pddl"
AKR_DOMAIN = Path(__file__).resolve().parents[1] / "smmp" / "domains" / "akr.pddl"
BAD_PROBLEMS = DATA / "bad_problems"


def run(capsys, argv: list[str]) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def assert_one_line(status: int, err: str, fragment: str) -> None:
    assert status == 2, err
    assert err.startswith("smmp: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    assert fragment in err, f"expected {fragment!r} in: {err}"


# -- stack files: declared ranges, checked when the stack is resolved ------------------------

STACKS = [
    ("[motion_backend]\nwaypoints = 1\n", "[motion_backend].waypoints: 1 is out of range; allowed: an int in [3, 10000]"),
    ("[motion_backend]\nwaypoints = -4\n", "[motion_backend].waypoints: -4 is out of range"),
    ("[motion_backend]\nwaypoints = 100000000\n", "[motion_backend].waypoints: 100000000 is out of range"),
    ("[motion_backend]\nretries = -3\n", "[motion_backend].retries: -3 is out of range; allowed: an int in [1, 1000]"),
    ("[motion_backend]\nvelocity_weights = [1.0, 0.5, 1.0]\n",
     "[motion_backend].velocity_weights: 3 values given; allowed: a list of finite floats of length 1 or 4"),
    ("[motion_backend]\nacceleration_weights = [1.0, -1.0, 1.0, 1.0]\n",
     "[motion_backend].acceleration_weights: -1.0 is out of range"),
    ("[motion_backend]\nmax_step = [0.5, 0.0, 0.5, 0.5]\n", "[motion_backend].max_step: 0.0 is out of range"),
    ("[motion_backend]\ntime_limit = 0\n", "[motion_backend].time_limit: 0.0 is out of range; allowed: a finite float > 0"),
    ("[motion_backend]\ncollision_margin = nan\n", "[motion_backend].collision_margin: nan is not a finite number"),
    ("[motion_backend]\ntrust_region = inf\n", "[motion_backend].trust_region: inf is not a finite number"),
    ("[motion_backend]\ngoal_fraction = 1.5\n", "[motion_backend].goal_fraction: 1.5 is out of range; allowed: a finite float in (0, 1]"),
    ("[motion_backend]\nsegment_samples = 1000\n", "[motion_backend].segment_samples: 1000 is out of range"),
    ("[motion_backend]\nmax_iterations = 0\n", "[motion_backend].max_iterations: 0 is out of range"),
    ("[motion_backend]\npenalty_initial = -1\n", "[motion_backend].penalty_initial: -1.0 is out of range"),
    ("[motion_backend]\nqp_solver = \"gurobi\"\n", "[motion_backend].qp_solver: 'gurobi' is not one of: piqp, osqp, qpsolvers:NAME"),
    ("[motion_backend]\nqp_solver = \"qpsolvers:nosuch\"\n", "[motion_backend].qp_solver: 'qpsolvers:nosuch': qpsolvers has no solver 'nosuch'"),
    ("[refiner]\ncandidates = 0\n", "[refiner].candidates: 0 is out of range; allowed: an int in [1, 1000]"),
    ("[refiner]\nclusters = 0\n", "[refiner].clusters: 0 is out of range"),
    ("[refiner]\nwindow = -1\n", "[refiner].window: -1 is out of range; allowed: an int in [0, 10]"),
    ("[refiner]\nmax_tries = 0\n", "[refiner].max_tries: 0 is out of range"),
    ("[refiner]\ncollision_margin = -0.1\n", "[refiner].collision_margin: -0.1 is out of range"),
    ("[initialiser]\nmax_yaw_step = 0\n", "[initialiser].max_yaw_step: 0.0 is out of range"),
    ("[initialiser]\nsnap_radius = -1\n", "[initialiser].snap_radius: -1.0 is out of range"),
    ("[task_planner]\nalias = \"lama-frist\"\n", "[task_planner].alias: 'lama-frist' is not one of: lama, lama-first"),
    ("[task_planner]\ntimeout = -1\n", "[task_planner].timeout: -1.0 is out of range"),
    ("[task_planner]\ntimeout = nan\n", "[task_planner].timeout: nan is not a finite number"),
    ("[motion_backend]\nname = \"rrt-connect\"\nattempts = 0\n", "[motion_backend].attempts: 0 is out of range"),
    ("[motion_backend]\nname = \"rrt-connect\"\nresolution = 0\n", "[motion_backend].resolution: 0.0 is out of range"),
    ("[motion_backend]\nname = \"bl1\"\nwaypoints = 1\n", "[motion_backend].waypoints: 1 is out of range; allowed: an int in [2, 10000]"),
    ("[motion_backend]\nname = \"bl2\"\nstop_fraction = 2\n", "[motion_backend].stop_fraction: 2.0 is out of range"),
    ("[refiner]\nname = \"region\"\nmax_solutions = 0\n", "[refiner].max_solutions: 0 is out of range"),
    ("[motion_backend]\nwaypoints = " + "[" * 40 + "]" * 40 + "\n", "TOML nested too deeply"),
    ("[motion_backend]\nwaypoints = " + "[" * 5000 + "]" * 5000 + "\n", "TOML nested too deeply"),
]


@pytest.mark.parametrize("body, fragment", STACKS, ids=[f"stack{i}" for i in range(len(STACKS))])
def test_a_bad_stack_is_refused_before_planning(tmp_path, capsys, body, fragment):
    stack = tmp_path / "s.toml"
    stack.write_text('method = "akr"\n' + body)
    out = tmp_path / "r.json"
    status, _, err = run(capsys, ["plan", "door_corridor", "--stack", stack, "--out", out])
    assert_one_line(status, err, fragment)
    assert str(stack) in err and not out.exists()


def test_compare_refuses_a_bad_stack_before_any_trial(tmp_path, capsys):
    stack = tmp_path / "s.toml"
    stack.write_text('method = "akr"\n[motion_backend]\nretries = -3\n')
    status, _, err = run(capsys, ["compare", "--problems", "door_corridor", "--stack", stack, "--methods", "akr",
                                  "--out", tmp_path / "cmp"])
    assert_one_line(status, err, "[motion_backend].retries: -3 is out of range")
    assert not (tmp_path / "cmp" / "trials.jsonl").exists()


# -- CLI values, checked before planning -----------------------------------------------------

def _file(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    return f


CLI = [
    (["plan", "door_corridor", "--seed", "-1"], "--seed: expected a non-negative integer, got -1"),
    (["plan", "door_corridor", "--start", "nan,0,0"], "--start: expected X,Y,YAW (three finite numbers)"),
    (["plan", "door_corridor", "--start", "inf,0,0"], "--start: expected X,Y,YAW (three finite numbers)"),
    (["plan", "door_corridor", "--start", "1,2"], "--start: expected X,Y,YAW"),
    (["plan", "door_corridor", "--start=-1,0,-inf"], "--start: expected X,Y,YAW (three finite numbers)"),
    (["plan", "door_corridor", "--start", "100,0,0"], "--start: (100, 0) is outside the arena"),
    (["plan", "door_corridor", "--start=-1,-40,0"], "is outside the arena"),
    (["plan", "door_corridor", "--start", "2.5,3,0"], "collides: base_link with corridor_left"),
    (["plan", "door_corridor", "--start=-4.98,0,0"], "with wall_south"),
    (["plan", "door_corridor", "--time-budget", "nan"], "--time-budget: must be positive and finite"),
    (["plan", "door_corridor", "--time-budget", "inf"], "--time-budget: must be positive and finite"),
    (["plan", "door_corridor", "--time-budget", "-1"], "--time-budget: must be positive"),
    (["plan", "door_corridor", "--out", "{file}/r.json"], "is a file, not a folder"),
    (["plan", "door_corridor", "--out", "{tmp}"], "is a folder; give a file name"),
    (["plan", "door_corridor", "--out", "/proc/smmp-result.json"], "cannot write in /proc"),
    (["compare", "--problems", "door_corridor", "--time-budget", "-1"], "--time-budget: must be positive"),
    (["compare", "--problems", "door_corridor", "--time-budget", "nan"], "--time-budget: must be positive"),
    (["compare", "--problems", "door_corridor", "--seed", "-2"], "--seed: expected a non-negative integer"),
    (["compare", "--problems", "door_corridor", "--out", "{file}"], "is a file, not a folder"),
    (["compare", "--problems", "door_corridor", "--out", "{file}/sub"], "is a file, not a folder"),
    (["compare", "--problems", "door_corridor", "--trials", "0"], "--trials: must be at least 1"),
    (["compare", "--problems", "door_corridor,door_corridor_copy"], "several folders hold a problem named 'door_corridor'"),
    (["task", AKR_DOMAIN, PDDL / "akr-household.pddl", "--timeout", "nan"], "--timeout: must be positive and finite"),
    (["task", AKR_DOMAIN, PDDL / "akr-household.pddl", "--timeout", "inf"], "--timeout: must be positive and finite"),
    (["task", AKR_DOMAIN, PDDL / "akr-household.pddl", "--timeout", "0"], "--timeout: must be positive"),
    (["task", AKR_DOMAIN, PDDL / "akr-household.pddl", "--param", "alias=lama-frist"], "alias: 'lama-frist' is not one of"),
    (["task", AKR_DOMAIN, PDDL / "akr-household.pddl", "--param", "timeout=nan"], "timeout: nan is not a finite number"),
    (["export", "{result}", "--dt", "nan"], "--dt nan: expected a positive, finite number"),
    (["export", "{result}", "--dt", "inf"], "--dt inf: expected a positive, finite number"),
    (["export", "{result}", "--dt", "1e-300"], "--dt 1e-300: out of range; allowed: 0.0001 to 10 seconds"),
    (["export", "{result}", "--out", "{tmp}"], "is a folder; give a file name"),
    (["show", "{result}", "--out", "{file}/page"], "is a file, not a folder"),
]


@pytest.mark.parametrize("argv, fragment", CLI, ids=[f"cli{i}" for i in range(len(CLI))])
def test_a_bad_cli_value_is_refused_up_front(tmp_path, capsys, monkeypatch, argv, fragment):
    copy = tmp_path / "door_corridor_copy"
    shutil.copytree(DOOR, copy)  # the same scene name in another folder
    monkeypatch.chdir(tmp_path)
    subs = {"{file}": str(_file(tmp_path)), "{tmp}": str(tmp_path), "{result}": str(_result_file(tmp_path))}
    args = [str(a) for a in argv]
    for k, v in subs.items():
        args = [a.replace(k, v) for a in args]
    if args[0] == "compare" and "--out" not in args:
        args += ["--out", str(tmp_path / "cmp")]
    status, _, err = run(capsys, args)
    assert_one_line(status, err, fragment)
    assert not (tmp_path / "cmp" / "trials.jsonl").exists()


# -- PDDL: depth, the domain a problem names -------------------------------------------------

def _toy(tmp_path, problem: str, domain: str | None = None) -> tuple[Path, Path]:
    d = tmp_path / "domain.pddl"
    d.write_text(domain or "(define (domain toy) (:requirements :strips :negative-preconditions)\n"
                           "  (:predicates (p) (q))\n"
                           "  (:action make-q :parameters () :precondition (p) :effect (q)))\n")
    p = tmp_path / "problem.pddl"
    p.write_text(problem)
    return d, p


BAD_PDDL = [
    ("(define (problem c) (:domain elsewhere) (:init (p)) (:goal (q)))", None,
     "(:domain elsewhere) names another domain than"),
    ("(define (problem c) (:init (p)) (:goal (q)))", None, "no (:domain NAME): a problem must name the domain"),
    ("(define (problem c) (:domain toy) (:init (p)) (:goal " + "(and " * 40 + "(q)" + ")" * 40 + "))", None,
     "nested too deeply (43 levels of parentheses; at most 32)"),
    ("(define (problem c) (:domain toy) (:init (p)) (:goal (q)))",
     "(define (domain toy) (:predicates (p) (q)) (:action a :parameters () :precondition " + "(not " * 40 + "(p)"
     + ")" * 40 + " :effect (q)))", "domain.pddl: nested too deeply"),
]


@pytest.mark.parametrize("problem, domain, fragment", BAD_PDDL, ids=[f"pddl{i}" for i in range(len(BAD_PDDL))])
def test_bad_pddl_is_one_line(tmp_path, capsys, problem, domain, fragment):
    d, p = _toy(tmp_path, problem, domain)
    status, _, err = run(capsys, ["task", d, p, "--timeout", "20"])
    assert_one_line(status, err, fragment)


# -- result files read by smmp show / smmp export --------------------------------------------

def _valid_result() -> dict:
    names = ["base_x", "base_y", "base_yaw", "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
             "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    return {"version": RESULT_VERSION, "problem": "door_corridor", "problem_path": str(DOOR),
            "problem_hash": scene_hash(DOOR), "method": "hand", "seed": 0, "start": [-2.0, 0.0, 0.0],
            "success": False, "failure_reason": "test", "steps": [
                {"action": "pick-akr(door, handle)", "verb": "pick-akr", "object": "door", "param": "handle",
                 "success": False, "trajectory": {"joint_names": names, "waypoints": [[-2.0, 0, 0] + [0.0] * 6]}}]}


def _result_file(tmp_path, doc=None) -> Path:
    p = tmp_path / "result.json"
    p.write_text(doc if isinstance(doc, str) else json.dumps(_valid_result() if doc is None else doc))
    return p


def _with(change):
    doc = _valid_result()
    change(doc)
    return doc


def _step(**kw):
    return lambda d: d["steps"][0].update(kw)


def _traj(**kw):
    return lambda d: d["steps"][0]["trajectory"].update(kw)


RESULTS = [
    ("not json {", "not a JSON result file"),
    ("[1, 2, 3]", "not an smmp plan result (expected a JSON object, got a list)"),
    ("{}", "not an smmp plan result (no 'version', no 'steps')"),
    ("[" * 100000 + "]" * 100000, "not a result file: JSON nested too deeply"),
    (_with(lambda d: d.pop("version")), "version: missing"),
    (_with(lambda d: d.update(version=99)), "version: the number 99 is not a result layout this smmp reads"),
    (_with(lambda d: d.update(version="1")), "version: the string '1' is not a result layout"),
    (_with(lambda d: d.pop("problem_hash")), "problem_hash: missing"),
    (_with(lambda d: d.update(problem_hash="md5:abc")), "problem_hash: expected 'sha256:' and 64 hex digits"),
    (_with(lambda d: d.update(problem="</script><script>alert(1)")), "problem: bad name"),
    (_with(lambda d: d.update(problem=3)), "problem: bad name 3"),
    (_with(lambda d: d.update(method=None)), "method: expected a string, got null"),
    (_with(lambda d: d.update(seed=-1)), "seed: expected a non-negative integer"),
    (_with(lambda d: d.update(start=[1, 2])), "start: expected [x, y, yaw], got [1, 2]"[:30]),
    (_with(lambda d: d.update(start="here")), "start: expected [x, y, yaw]"),
    (_with(lambda d: d.update(start=[float("nan"), 0, 0])), "start[0]: expected a finite number, got the number nan"),
    (_with(lambda d: d.update(success="yes")), "success: expected true or false"),
    (_with(lambda d: d.update(steps={"a": 1})), "steps: expected a list of step records, got an object"),
    (_with(lambda d: d.update(steps=[3])), "steps[0]: expected a step record"),
    (_with(lambda d: d["steps"][0].pop("verb")), "steps[0].verb: missing"),
    (_with(_step(object=None)), "steps[0].object: expected a string, got null"),
    (_with(_step(duration_s=-1)), "steps[0].duration_s: expected a number >= 0"),
    (_with(_step(duration_s=float("inf"))), "steps[0].duration_s: expected a finite number"),
    (_with(_step(trajectory=[1, 2])), "steps[0].trajectory: expected an object, got a list"),
    (_with(_traj(joint_names="base_x")), "steps[0].trajectory.joint_names: expected a non-empty list"),
    (_with(_traj(waypoints=[])), "steps[0].trajectory.waypoints: expected a non-empty list"),
    (_with(_traj(waypoints=[[0.0] * 9, [0.0] * 8])), "steps[0].trajectory.waypoints[1]: expected 9 numbers"),
    (_with(_traj(waypoints=[[0.0] * 8 + [float("nan")]])), "waypoints[0]: expected finite numbers, got the number nan"),
    (_with(_traj(waypoints=[[0.0] * 8 + ["x"]])), "waypoints[0]: expected finite numbers, got the string 'x'"),
    (_with(_traj(joint_names=["a"] * 9)), "steps[0].trajectory: "),
    (_with(_traj(waypoints=[[1e300] + [0.0] * 8])), "waypoints[0]: 1e+300 is out of range"),
    (_with(lambda d: d.update(start=[-2.0, 1e9, 0.0])), "start[1]: 1e+09 is out of range"),
    (_with(_step(verb="fly-akr")), "steps[0]"),
    (_with(lambda d: d.update(problem_hash="sha256:" + "0" * 64)), "its scene has changed since this result"),
    (_with(lambda d: d.update(problem_path="/nowhere", problem="no_such_problem")),
     "no problem 'no_such_problem' is on the search path"),
]


@pytest.mark.parametrize("doc, fragment", RESULTS, ids=[f"result{i}" for i in range(len(RESULTS))])
@pytest.mark.parametrize("command", ["show", "export"])
def test_a_bad_result_file_is_one_line(tmp_path, capsys, command, doc, fragment):
    path = _result_file(tmp_path, doc)
    argv = [command, path, "--out", tmp_path / ("page" if command == "show" else "t.json")]
    status, _, err = run(capsys, argv)
    assert_one_line(status, err, fragment)
    assert str(path) in err


def test_a_result_is_not_replayed_onto_another_scene_that_shares_its_names(tmp_path, capsys):
    other = tmp_path / "door_corridor"
    shutil.copytree(DOOR, other)
    scene = other / "scene.toml"
    scene.write_text(scene.read_text().replace("xyz = [-5.0, 0.0, 1.03]", "xyz = [-4.5, 0.0, 1.03]"))
    path = _result_file(tmp_path)
    status, _, err = run(capsys, ["show", path, "--problem", other, "--out", tmp_path / "page"])
    assert_one_line(status, err, "its scene has changed since this result was planned")


# -- unsolvable is unsolvable: exit 1 and why ------------------------------------------------

UNSOLVABLE = [
    ("(define (problem c) (:domain toy) (:init (p)) (:goal (and (q) (not (q)))))", None, "fast-downward",
     "the goal is contradictory (it simplifies to false)"),
    ("(define (problem c) (:domain toy) (:init (p) (not (p))) (:goal (q)))", None, "fast-downward",
     "the initial state states (p) both true and false"),
    ("(define (problem c) (:domain toy) (:init (p)) (:goal (q)))",
     "(define (domain toy) (:requirements :strips) (:predicates (p) (q)))", "fast-downward",
     "there is no action and the goal does not hold in the initial state"),
    ("(define (problem c) (:domain toy) (:init) (:goal (q)))", None, "siw-bfsf",
     "proved the goal unreachable"),
]


@pytest.mark.parametrize("problem, domain, planner, why", UNSOLVABLE, ids=[f"unsolvable{i}" for i in range(len(UNSOLVABLE))])
def test_an_unsolvable_task_exits_1_and_says_why(tmp_path, capsys, problem, domain, planner, why):
    from smmp.registry import default_registry

    if not default_registry().component("task_planner", planner).available:
        pytest.skip(f"{planner} is not installed here")
    d, p = _toy(tmp_path, problem, domain)
    status, out, err = run(capsys, ["task", d, p, "--planner", planner, "--timeout", "20"])
    assert status == 1, out + err
    assert "status: unsolvable" in out and why in out, out


def test_the_corpus_has_at_least_100_cases():
    problems = [p for p in BAD_PROBLEMS.iterdir() if p.is_dir()]
    from . import test_stack

    old_stacks = len(test_stack.test_bad_stack_files_name_file_and_key.pytestmark[0].args[1])
    total = len(problems) + old_stacks + len(STACKS) + 1 + len(CLI) + len(BAD_PDDL) + len(RESULTS) + 1 \
        + len(UNSOLVABLE)
    assert total >= 100, total
