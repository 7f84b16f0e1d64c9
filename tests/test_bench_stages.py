"""The stage-timing benchmark (python -m smmp.bench_stages) runs and reports every stage."""

import json
import subprocess
import sys

from smmp.bench_stages import STAGES, summarise, trial_stages


def test_tiny_run_prints_every_stage_and_writes_the_numbers(tmp_path):
    out = tmp_path / "stages.json"
    proc = subprocess.run([sys.executable, "-m", "smmp.bench_stages", "--tiny", "--json", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    for word in ("interpreter", "imports + plugins", "first task plan", *(s[:-2] for s in STAGES), "planning"):
        assert word in proc.stdout
    doc = json.loads(out.read_text())
    (problem, rows), = doc["trials"].items()
    assert problem == "door_corridor" and len(rows) == 1 and rows[0]["success"]
    row = rows[0]
    # the stages add up to the planning time the benchmark table reports
    assert abs(sum(row[s] for s in STAGES) - row["planning_s"]) < 1e-9
    assert doc["startup"]["imports_s"] > 0 and doc["startup"]["first_task_plan_s"] > 0


def test_stages_of_a_result_sum_its_steps():
    class Step:
        def __init__(self, **t):
            self.timings = t

    class Result:
        task_plan = {"time_s": 0.25}
        planning_time_s = 1.0
        steps = (Step(build_s=0.01, refine_s=0.2, motion_s=0.3, validate_s=0.04),
                 Step(build_s=0.01, refine_s=0.1, motion_s=0.05, validate_s=0.02))

    row = trial_stages(Result())
    assert row["task_plan_s"] == 0.25 and abs(row["refine_s"] - 0.3) < 1e-12
    assert abs(row["other_s"] - (1.0 - 0.25 - 0.02 - 0.3 - 0.35 - 0.06)) < 1e-12
    s = summarise([{**row, "seed": 0, "success": True, "wall_s": 1.1}])
    assert s["successes"] == 1 and s["motion_s"]["median"] == row["motion_s"]
