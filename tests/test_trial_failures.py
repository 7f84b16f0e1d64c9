"""Failures are recorded, not hidden: a component that raises ends its trial as `error` with
the traceback in the result file (not on the terminal), a documented fallback is counted in
the table, and a component the backend never uses is warned about when the stack resolves."""

from __future__ import annotations

import json
import re

import pytest

from smmp.registry import default_registry
from smmp.stack import load_stack_file, method_stack

from .conftest import run_cli
from .throwaway import install_plugin

#: Initialisers that misbehave on purpose, installed as a real plugin so that the
#: benchmark's worker processes find them too.
MISBEHAVING = '''
    import os

    import numpy as np

    from smmp.components import Component
    from smmp.hookspecs import hookimpl
    from smmp.motion import InitialGuess


    def line(problem, query, waypoints):
        s = np.linspace(0.0, 1.0, waypoints)[:, None]
        return (1 - s) * problem.q_start[None] + s * np.asarray(query.q_goal)[None]


    class Raising:
        def initial_trajectory(self, problem, query, waypoints):
            raise ValueError("this initialiser always raises")


    class FallingBack:
        def initial_trajectory(self, problem, query, waypoints):
            return InitialGuess(line(problem, query, waypoints), "test: a straight line instead")


    class Aborting:
        """Aborts the process (as a crashing C++ extension would) in trials of seed 1."""

        def initial_trajectory(self, problem, query, waypoints):
            if query.seed // 1000 == 1:
                os.abort()
            return InitialGuess(line(problem, query, waypoints))


    @hookimpl
    def smmp_initialisers():
        return [Component("initialiser", "raising-init", Raising), Component("initialiser", "fallback-init", FallingBack),
                Component("initialiser", "aborting-init", Aborting)]
'''

#: A stack that reaches the backend quickly: one goal, one short SQP.
FAST = ('method = "akr"\n[refiner]\nwindow = 0\ncandidates = 1\nclusters = 1\n'
        '[motion_backend]\nretries = 1\nmax_iterations = 1\nrefine_passes = 0\n')


def stack_file(folder, name: str, initialiser: str):
    path = folder / f"{name}.toml"
    path.write_text(FAST + f'[initialiser]\nname = "{initialiser}"\n')
    return path


@pytest.fixture
def misbehaving(tmp_path) -> dict[str, str]:
    """The environment in which smmp (and its worker processes) find the MISBEHAVING plugin."""
    site = tmp_path / "site"
    site.mkdir()
    return install_plugin(site, MISBEHAVING)


def test_a_raising_component_and_a_fallback_are_recorded_not_hidden(tmp_path, misbehaving):
    env = misbehaving
    out = tmp_path / "cmp"
    status, table, err = run_cli(
        "compare", "--problems", "rigid_pick_place", "--methods", "none",
        "--stack", str(stack_file(tmp_path, "raises", "raising-init")),
        "--stack", str(stack_file(tmp_path, "falls", "fallback-init")),
        "--trials", "1", "--time-budget", "2", "--out", str(out), env=env)
    assert status == 0, err
    assert "Traceback" not in err and "Traceback" not in table
    rows = {r["method"]: r for r in map(json.loads, (out / "trials.jsonl").read_text().splitlines())}

    raised = rows["raises"]
    assert not raised["success"] and raised["failure"] == "error" and raised["failure_kind"] == "pick-akr: error"
    assert "ValueError: this initialiser always raises" in raised["failure_reason"]
    detail = json.loads((out / "results" / "rigid_pick_place" / "raises" / "seed-0.json").read_text())
    tb = detail["steps"][0]["info"]["traceback"]
    assert tb.startswith("Traceback") and "raise ValueError" in tb
    assert re.search(r"\| rigid_pick_place \| raises \| 1 \| 0% \[0, 79\] \|.*pick-akr: error x1 \|", table), table

    fell = rows["falls"]
    assert fell["fallbacks"] and fell["fallbacks"][0] == {"action": fell["actions"][0], "verb": "pick-akr",
                                                          "fallback": "test: a straight line instead"}
    assert "pick-akr: fallback x1" in re.search(r"\| rigid_pick_place \| falls \|.*", table).group(0)
    summary = (out / "summary.csv").read_text().splitlines()
    assert summary[0].split(",").index("fallback_trials") >= 0
    assert any(line.startswith("rigid_pick_place,falls,") and ",1," in line for line in summary[1:])


def test_a_component_the_backend_never_uses_is_warned_when_the_stack_resolves(tmp_path, capsys):
    registry = default_registry()
    mine = tmp_path / "mine.toml"
    mine.write_text('method = "rrtc"\n[initialiser]\nname = "astar"\n')
    assert load_stack_file(mine, registry).warnings == (
        f"{mine}: warning: [initialiser] 'astar' is ignored: motion_backend 'rrt-connect' does not use the "
        "stack's initialiser",)
    switched = tmp_path / "switched.toml"
    switched.write_text('method = "akr"\n[motion_backend]\nname = "rrt-connect"\n')
    assert len(load_stack_file(switched, registry).warnings) == 1  # akr's astar, now unused
    assert method_stack(registry, "rrtc").warnings == ()  # a method's own placeholder: no word
    plain = tmp_path / "plain.toml"
    plain.write_text('method = "rrtc"\n[motion_backend]\nattempts = 2\n')
    assert load_stack_file(plain, registry).warnings == ()  # neither chosen nor mentioned by the file

    status, _, err = run_cli("plan", "door_corridor", "--stack", str(mine), "--time-budget", "0.01", "--quiet")
    assert status == 1 and err.count("is ignored: motion_backend 'rrt-connect'") == 1


def test_unused_must_name_other_kinds():
    from smmp.components import Component

    with pytest.raises(ValueError):
        Component("motion_backend", "x", dict, unused=("motion_backend",))
    assert Component("motion_backend", "x", dict, unused=("initialiser",)).unused == ("initialiser",)


def test_a_trial_that_aborts_is_a_crash_the_run_goes_on_and_it_is_not_run_again(tmp_path, misbehaving):
    out = tmp_path / "cmp"
    argv = ("compare", "--problems", "rigid_pick_place", "--methods", "none",
            "--stack", str(stack_file(tmp_path, "aborts", "aborting-init")), "--trials", "3", "--time-budget", "2",
            "--jobs", "2", "--out", str(out))
    status, table, err = run_cli(*argv, env=misbehaving)
    assert status == 0, err
    rows = {r["seed"]: r for r in map(json.loads, (out / "trials.jsonl").read_text().splitlines())}
    assert sorted(rows) == [0, 1, 2]
    crash = rows[1]
    assert crash["failure"] == "crash" and crash["failure_kind"] == "crash" and not crash["success"]
    assert "killed by SIGABRT" in crash["failure_reason"]
    for seed in (0, 2):  # planned to the end in the other worker, or in the one that replaced the dead
        assert rows[seed]["failure"] != "crash" and rows[seed]["steps"], rows[seed]["failure_reason"]
    assert re.search(r"\| rigid_pick_place \| aborts \| 3 \|.*crash x1", table), table

    status, _, err = run_cli(*argv, env=misbehaving)
    assert status == 0 and "3 trials already" in err and "0 to run" in err
    assert "1 crashed trial(s) kept as crashes, not run again (--retry-crashed runs them)" in err

    status, table, err = run_cli(*argv, "--retry-crashed", env=misbehaving)
    assert status == 0 and "1 crashed trial(s) run again (--retry-crashed)" in err
    assert "[1/1] rigid_pick_place aborts seed 1:" in err and "crash" in err
    assert len((out / "trials.jsonl").read_text().splitlines()) == 4
    assert re.search(r"\| rigid_pick_place \| aborts \| 3 \|.*crash x1", table), table
