"""Benchmark of the ``akr`` method (SMMP+TO) over seeded random starts, in one process.

    python docs/bench_akr.py [PROBLEM ...] [--trials 50] [--first-seed 0] [--stack FILE]
                             [--set key=value ...] [--json out.json] [--profile out.html]

For each problem folder (default: problems/door_corridor and problems/kitchen_drawer) it
runs ``smmp.orchestrator.plan_problem`` for seeds first..first+trials-1 (each seed samples
its own start from the problem's start region, exactly as ``smmp plan --seed N`` does) and
prints success rate, median/p90 planning time, median base and arm effort, and the time
split (goal selection, motion, validation). ``--set motion_backend.waypoints=40`` overrides
a component parameter (values parsed as TOML). This is a benchmark, not a test.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tomllib
from collections import Counter

import numpy as np


def make_stack(registry, stack_file, overrides):
    from smmp.stack import load_stack_file, method_stack, stack_from_dict

    if not overrides:
        return load_stack_file(stack_file, registry) if stack_file else method_stack(registry, "akr")
    data: dict = tomllib.loads(open(stack_file).read()) if stack_file else {"method": "akr"}
    for item in overrides:
        key, value = item.split("=", 1)
        kind, param = key.split(".", 1)
        data.setdefault(kind, {})[param] = tomllib.loads(f"v = {value}")["v"]
    return stack_from_dict(data, registry, "bench")


def run(problem_dir, stack, registry, seeds, quiet=False):
    from smmp.actions import PlanningSettings
    from smmp.orchestrator import plan_problem
    from smmp.problem import load_problem
    from smmp.tasks import actions_for

    problem = load_problem(problem_dir)
    rows = []
    for seed in seeds:
        t0 = time.perf_counter()
        actions, task_plan = actions_for(problem, stack, registry)
        r = plan_problem(problem, stack, registry, seed=seed, settings=PlanningSettings(),
                         actions=actions, task_plan=task_plan)
        wall = time.perf_counter() - t0
        split = Counter()
        for s in r.steps:
            for k, v in s.timings.items():
                split[k] += v
        rows.append({"seed": seed, "success": r.success, "time": r.planning_time_s, "wall": wall,
                     "base": r.base_effort_m, "arm": r.arm_effort_rad, "reason": r.failure_reason,
                     "split": dict(split)})
        if not quiet:
            print(f"  seed {seed:3d} {'ok  ' if r.success else 'FAIL'} {r.planning_time_s:6.2f} s  "
                  f"base {r.base_effort_m:5.2f}  arm {r.arm_effort_rad:5.2f}  "
                  + " ".join(f"{k[:-2]} {v:.2f}" for k, v in split.items()) + (f"  {r.failure_reason}" if not r.success else ""),
                  flush=True)
    return rows


def summarise(name, rows):
    ok = [r for r in rows if r["success"]]
    t = np.array([r["time"] for r in rows])
    split = Counter()
    for r in rows:
        split.update(r["split"])
    n = len(rows)
    line = (f"| {name} | {len(ok)}/{n} ({100 * len(ok) / n:.0f}%) | {np.median(t):.2f} | {np.percentile(t, 90):.2f} | "
            f"{np.median([r['base'] for r in ok]) if ok else float('nan'):.2f} | "
            f"{np.median([r['arm'] for r in ok]) if ok else float('nan'):.2f} | "
            + " / ".join(f"{split[k] / n:.2f}" for k in ("refine_s", "motion_s", "validate_s")) + " |")
    reasons = Counter(r["reason"].split(":")[0] + ":" + r["reason"].split(":")[1] if ":" in r["reason"] else r["reason"]
                      for r in rows if not r["success"])
    return line, reasons


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("problems", nargs="*", default=["problems/door_corridor", "problems/kitchen_drawer"])
    ap.add_argument("--trials", type=int, default=50)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--stack", default=None)
    ap.add_argument("--set", action="append", default=[], metavar="KIND.PARAM=VALUE")
    ap.add_argument("--json", default=None)
    ap.add_argument("--profile", default=None, help="write a pyinstrument HTML profile (needs pyinstrument)")
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--start-clearance", type=float, default=None,
                    help="override smmp.orchestrator.START_CLEARANCE (m) for start sampling")
    args = ap.parse_args(argv)

    from smmp.registry import default_registry
    import smmp.orchestrator as orch

    if args.start_clearance is not None:  # workaround while the home arm pose is within 5 cm of itself
        orch.START_CLEARANCE = args.start_clearance

    registry = default_registry()
    stack = make_stack(registry, args.stack, args.set)
    seeds = range(args.first_seed, args.first_seed + args.trials)
    profiler = None
    if args.profile:
        from pyinstrument import Profiler

        profiler = Profiler()
        profiler.start()
    results = {}
    for p in args.problems:
        print(p, flush=True)
        results[p] = run(p, stack, registry, seeds, args.quiet)
    if profiler:
        profiler.stop()
        open(args.profile, "w").write(profiler.output_html())
    print("\n| problem | success | median time (s) | p90 time (s) | median base effort (m) | median arm effort (rad) "
          "| mean refine / motion / validate (s) |")
    print("|---|---|---|---|---|---|---|")
    for p, rows in results.items():
        line, reasons = summarise(p.rstrip("/").split("/")[-1], rows)
        print(line)
    for p, rows in results.items():
        _, reasons = summarise(p, rows)
        for k, v in reasons.items():
            print(f"  {p}: {v} x {k}")
    if args.json:
        json.dump({"stack": stack.to_dict(), "results": results}, open(args.json, "w"), indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
