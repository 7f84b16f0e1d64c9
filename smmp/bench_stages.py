"""Where a whole task's planning time goes, stage by stage, for shipped problems.

    python -m smmp.bench_stages [--problems door_corridor,kitchen_drawer] [--seeds 10]
                                [--method akr] [--profile 25] [--tiny] [--json FILE]

Two parts, printed separately:

* **start-up** (once, in fresh child processes): the bare interpreter (``python -c pass``),
  importing smmp with every plugin registered, loading the first problem, and its first
  task plan (the search itself: the child runs without ``$SMMP_TASK_PLAN_CACHE``; later
  plans of the same content come from the process cache, :func:`smmp.taskplan.solve_cached`);
* **per trial** (this process, seeds ``0..N-1``, one :class:`smmp.Planner` per trial as
  ``smmp compare`` makes): task plan, building the action problems, goal selection
  (refine), motion, validation — the orchestrator's own per-action timings summed over a
  plan's actions; a backend that validated its own result (trajopt, rrtc) has the
  validator's work in its motion time, the orchestrator's check then being the same
  verdict (:func:`smmp.validate.validate`) — and ``other`` (component creation,
  bookkeeping), median and p90 over the trials, next to the whole planning time the
  benchmark table reports.

With ``--profile K`` the trials run under cProfile and the top K entries by cumulative
time are printed. ``--tiny`` is one seed of the first problem (a smoke test). This is a
measurement, not a test: on a shared machine the numbers move with the load, which is
printed beside them.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

STAGES = ("task_plan_s", "build_s", "refine_s", "motion_s", "validate_s", "other_s")
DEFAULT_PROBLEMS = ("door_corridor", "kitchen_drawer")

_CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from smmp.planner import Planner
from smmp.registry import default_registry
registry = default_registry()
t1 = time.perf_counter()
planner = Planner(sys.argv[1], method=sys.argv[2], registry=registry)
t2 = time.perf_counter()
task = planner.task_plan()
t3 = time.perf_counter()
print(json.dumps({"imports_s": t1 - t0, "load_problem_s": t2 - t1, "first_task_plan_s": t3 - t2,
                  "cached": bool(task.record.get("cached", False))}))
"""


def _wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def startup(problem: str, method: str) -> dict:
    """Start-up costs measured in fresh child processes (see the module docstring)."""
    interpreter = _wall([sys.executable, "-c", "pass"])
    t0 = time.perf_counter()
    from smmp.taskplan import CACHE_DIR_ENV

    env = {k: v for k, v in os.environ.items() if k != CACHE_DIR_ENV}  # the first search, not a cached plan
    out = subprocess.run([sys.executable, "-c", _CHILD, problem, method], check=True, capture_output=True, text=True,
                         env=env)
    child_wall = time.perf_counter() - t0
    parts = json.loads(out.stdout.strip().splitlines()[-1])
    return {"interpreter_s": interpreter, **parts, "child_wall_s": child_wall}


def trial_stages(result) -> dict:
    """Per-stage seconds of one :class:`~smmp.orchestrator.PlanResult`."""
    out = {k: 0.0 for k in STAGES}
    out["task_plan_s"] = float(result.task_plan.get("time_s", 0.0))
    for step in result.steps:
        for k in ("build_s", "refine_s", "motion_s", "validate_s"):
            out[k] += float(step.timings.get(k, 0.0))
    out["other_s"] = max(0.0, result.planning_time_s - sum(out[k] for k in STAGES[:-1]))
    out["planning_s"] = result.planning_time_s
    return out


def run_trials(problem: str, method: str, seeds: range, registry) -> list[dict]:
    from smmp.planner import Planner

    rows = []
    for seed in seeds:
        t0 = time.perf_counter()
        planner = Planner(problem, method=method, registry=registry)
        result = planner.plan(seed=seed)
        row = trial_stages(result)
        row.update(seed=seed, success=result.success, wall_s=time.perf_counter() - t0)
        rows.append(row)
    return rows


def _p90(xs: list[float]) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.9 * (len(xs) - 1))))]


def summarise(rows: list[dict]) -> dict:
    cols = (*STAGES, "planning_s", "wall_s")
    return {"trials": len(rows), "successes": sum(r["success"] for r in rows),
            **{c: {"median": statistics.median(r[c] for r in rows), "p90": _p90([r[c] for r in rows])} for c in cols}}


def format_report(start: dict, summaries: dict[str, dict]) -> str:
    lines = ["start-up (fresh processes):",
             f"  interpreter {start['interpreter_s']:.3f} s, imports + plugins {start['imports_s']:.3f} s, "
             f"load problem {start['load_problem_s']:.3f} s, first task plan {start['first_task_plan_s']:.3f} s "
             f"(child process {start['child_wall_s']:.3f} s in all)"]
    head = ["problem", "ok", *[c[:-2] for c in STAGES], "planning", "wall"]
    lines += ["", "per trial, median / p90 in seconds:", "  " + " ".join(f"{h:>15}" for h in head)]
    for problem, s in summaries.items():
        cells = [f"{problem:>15}", f"{s['successes']}/{s['trials']:<13}"]
        cells += [f"{s[c]['median']:6.3f}/{s[c]['p90']:<8.3f}" for c in (*STAGES, "planning_s", "wall_s")]
        lines.append("  " + " ".join(cells))
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", default=",".join(DEFAULT_PROBLEMS), help="comma-separated problem names or folders")
    ap.add_argument("--seeds", type=int, default=10, help="trials per problem (seeds 0..N-1)")
    ap.add_argument("--method", default="akr")
    ap.add_argument("--profile", type=int, default=0, metavar="K", help="print the top K cProfile entries")
    ap.add_argument("--tiny", action="store_true", help="one seed of the first problem")
    ap.add_argument("--json", default=None, metavar="FILE", help="also write the numbers as JSON")
    args = ap.parse_args(argv)
    problems = [p for p in args.problems.split(",") if p]
    if not problems or args.seeds < 1:
        ap.error("need at least one problem and one seed")
    if args.tiny:
        problems, args.seeds = problems[:1], 1

    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    start = startup(problems[0], args.method)
    from smmp.registry import default_registry

    registry = default_registry()
    profiler = None
    if args.profile:
        import cProfile

        profiler = cProfile.Profile()
        profiler.enable()
    rows = {p: run_trials(p, args.method, range(args.seeds), registry) for p in problems}
    if profiler is not None:
        profiler.disable()
    summaries = {p: summarise(r) for p, r in rows.items()}
    print(format_report(start, summaries))
    print(f"load average {os.getloadavg()[0]:.2f} afterwards")
    if profiler is not None:
        import pstats

        print()
        pstats.Stats(profiler, stream=sys.stdout).sort_stats("cumulative").print_stats(args.profile)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"startup": start, "summaries": summaries, "trials": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
