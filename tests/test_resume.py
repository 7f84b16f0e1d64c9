"""Honest resume: every trial row records what determined it, a changed configuration is
re-planned (and said so), and rows of two configurations never share a table line."""

from __future__ import annotations

import json
import re

from smmp.benchmark import TRIALS_FILE, Trial, config_hash, format_table, plan_resume, summarise, trial_config
from smmp.cli import main
from smmp.commands.plan import planning_settings
from smmp.locate import find_problem, scene_hash
from smmp.registry import default_registry
from smmp.stack import method_stack


def _config(problem="door_corridor", budget=None, seed=0, method="akr"):
    registry = default_registry()
    folder = find_problem(problem)
    return trial_config(scene_hash(folder), method_stack(registry, method), planning_settings(budget), seed, registry)


def test_the_configuration_covers_stack_problem_settings_and_seed():
    base = _config()
    assert set(base) == {"hash", "trial", "stack", "problem", "smmp", "plugins", "settings"}
    assert _config() == base  # deterministic
    assert _config(seed=1)["hash"] == base["hash"] and _config(seed=1)["trial"] != base["trial"]
    assert _config(budget=5.0)["settings"] != base["settings"] and _config(budget=5.0)["hash"] != base["hash"]
    assert _config(method="rrtc")["stack"] != base["stack"]
    assert _config(problem="kitchen_drawer")["problem"] != base["problem"]


def _row(trial: Trial, success=True) -> dict:
    return {"problem": trial.key[0], "method": trial.stack_name, "seed": trial.seed, "success": success,
            "failure_kind": "" if success else "place-akr: collision", "planning_time_s": 1.0,
            "base_effort_m": 1.0, "arm_effort_rad": 1.0, "config": dict(trial.config)}


def test_resume_says_which_part_changed_and_counts_each_stack():
    old = [Trial("/p", "s", seed, "door_corridor", _config(seed=seed)) for seed in (0, 1)]
    new = [Trial("/p", "s", seed, "door_corridor", _config(budget=5.0, seed=seed)) for seed in (0, 1, 2)]
    todo, done, notes = plan_resume(new, [_row(t) for t in old])
    assert [t.seed for t in todo] == [0, 1, 2] and done == 0
    assert notes == ["2 trial(s) of stack s re-planned: configuration changed (the planning settings "
                     "(time budget, goal tries, ...))"]
    todo, done, notes = plan_resume(old, [_row(t) for t in old])
    assert todo == [] and done == 2 and notes == []
    unhashed = [{k: v for k, v in _row(t).items() if k != "config"} for t in old]
    assert "written by an older smmp" in plan_resume(old, unhashed)[2][0]


def test_a_name_with_two_configurations_gets_two_table_lines_never_one():
    a = [_row(Trial("/p", "s", seed, "door_corridor", _config(seed=seed))) for seed in (0, 1)]
    b = [_row(Trial("/p", "s", seed, "door_corridor", _config(budget=5.0, seed=seed)), success=False)
         for seed in (0, 1)]
    summary = summarise(a + b)
    assert len(summary) == 2 and sorted(s["successes"] for s in summary) == [0, 2]
    labels = {s["method"] for s in summary}
    assert labels == {f"s @{config_hash(a[0])[7:15]}", f"s @{config_hash(b[0])[7:15]}"}
    assert "planned under several configurations" in format_table(summary)
    assert "several configurations" not in format_table(summarise(a))


def test_editing_one_parameter_of_a_stack_file_replans_exactly_that_stacks_trials(tmp_path, capsys):
    for name in ("keep", "edit"):
        (tmp_path / f"{name}.toml").write_text('method = "akr"\n[motion_backend]\nretries = 1\n')
    out = tmp_path / "cmp"
    argv = ["compare", "--problems", "rigid_pick_place", "--methods", "none", "--stack", str(tmp_path / "keep.toml"),
            "--stack", str(tmp_path / "edit.toml"), "--trials", "2", "--time-budget", "0.1", "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    before = (out / TRIALS_FILE).read_text().splitlines()
    assert len(before) == 4

    (tmp_path / "edit.toml").write_text('method = "akr"\n[motion_backend]\nretries = 2\n')
    assert main(argv) == 0
    table, err = capsys.readouterr()
    assert "resuming: 2 trials already" in err
    assert ("2 trial(s) of stack edit re-planned: configuration changed (the stack's components or parameters)"
            in err)
    assert re.findall(r"\] rigid_pick_place (\w+) seed", err) == ["edit", "edit"]
    assert "2 row(s) of these trials under other configurations stay in" in err
    after = (out / TRIALS_FILE).read_text().splitlines()
    assert after[:4] == before and len(after) == 6  # the old rows stay in the file
    assert {json.loads(line)["method"] for line in after[4:]} == {"edit"}
    assert re.search(r"\| rigid_pick_place \| edit \| 2 \|", table) and "@" not in table

    assert main(argv) == 0  # unchanged: nothing runs
    assert "0 to run" in capsys.readouterr()[1]


def test_compare_runs_every_method_seed_by_seed_so_a_drifting_machine_slows_them_alike(tmp_path, capsys):
    for name in ("first", "second"):
        (tmp_path / f"{name}.toml").write_text('method = "akr"\n[motion_backend]\nretries = 1\n')
    argv = ["compare", "--problems", "rigid_pick_place", "--methods", "none", "--stack", str(tmp_path / "first.toml"),
            "--stack", str(tmp_path / "second.toml"), "--trials", "2", "--time-budget", "0.1", "--jobs", "1",
            "--out", str(tmp_path / "cmp")]
    assert main(argv) == 0
    order = re.findall(r"\] rigid_pick_place (\w+) seed (\d+)", capsys.readouterr()[1])
    assert order == [("first", "0"), ("second", "0"), ("first", "1"), ("second", "1")]
