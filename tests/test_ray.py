"""`smmp compare --executor ray`: trials as Ray tasks, rows streamed into the driver's
trials.jsonl, the same rows as local worker processes give (timings apart)."""

from __future__ import annotations

import json
import tomllib
import sys

import pytest

from smmp.cli import main
from smmp.errors import SmmpError
from smmp.executors import make_executor

from .test_plan_e2e import strip_timings
from .test_trial_failures import FAST

#: How a trial ran rather than what it planned: timings, and whether this worker had the
#: task plan cached already (which worker gets which trial differs between executors).
HOW_IT_RAN = {"cached"}


def _rows(out) -> dict:
    rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]

    def plain(obj):
        if isinstance(obj, dict):
            return {k: plain(v) for k, v in obj.items() if k not in HOW_IT_RAN}
        return [plain(v) for v in obj] if isinstance(obj, list) else obj

    return {(r["problem"], r["method"], r["seed"]): plain(strip_timings(r)) for r in rows}


def test_without_ray_the_option_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    with pytest.raises(SmmpError, match=r'--executor ray: Ray is not installed; install it with .*pip install -e "\.\[ray\]"'):
        make_executor("ray", 2)
    with pytest.raises(SmmpError, match="--address: only with --executor ray"):
        make_executor("local", 2, "auto")
    with pytest.raises(SmmpError, match="unknown executor 'dask'"):
        make_executor("dask", 2)


def test_compare_on_a_local_ray_instance_gives_the_rows_of_a_local_run(tmp_path, capsys):
    ray = pytest.importorskip("ray")
    stack = tmp_path / "fast.toml"
    stack.write_text(FAST + '[initialiser]\nname = "interpolated"\n')
    argv = ["compare", "--problems", "rigid_pick_place", "--methods", "none", "--stack", str(stack),
            "--trials", "2", "--time-budget", "5"]
    assert main(argv + ["--out", str(tmp_path / "local")]) == 0
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
    try:
        assert main(argv + ["--executor", "ray", "--out", str(tmp_path / "ray")]) == 0
        local, remote = _rows(tmp_path / "local"), _rows(tmp_path / "ray")
        assert len(remote) == 2 and remote == local
        assert all(r["problem_path"] == local[k]["problem_path"] for k, r in remote.items())  # the driver's folder
        capsys.readouterr()
        assert main(argv + ["--executor", "ray", "--out", str(tmp_path / "ray")]) == 0  # resumes the same way
        assert "resuming: 2 trials already" in capsys.readouterr()[1]
    finally:
        ray.shutdown()


def test_a_ray_task_rebuilds_a_problem_folder_its_node_does_not_have(tmp_path):
    """On a cluster node without the driver's files, the task plans on a copy made from the
    folder's contents (which the driver sends along), checked by the content hash."""
    import shutil

    from smmp.benchmark import Trial
    from smmp.commands.plan import planning_settings
    from smmp.executors import Job, _ray_trial
    from smmp.locate import find_problem, problem_files, scene_hash

    folder = tmp_path / "gone" / "rigid_pick_place"
    shutil.copytree(find_problem("rigid_pick_place"), folder)
    digest, files = scene_hash(folder), problem_files(folder)
    stack = tmp_path / "fast.toml"
    stack.write_text(FAST)
    shutil.rmtree(folder)  # as on a node that never had it
    job = Job(Trial(str(folder), "fast", 0, "rigid_pick_place"),
              {"data": tomllib.loads(FAST), "where": str(stack)}, planning_settings(5.0))
    result = _ray_trial(job, digest, files)
    assert result["problem_hash"] == digest and result["problem"] == "rigid_pick_place"
    assert result["steps"] and result["problem_path"] != str(folder)
