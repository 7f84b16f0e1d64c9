"""``smmp plan PROBLEM``: plan one problem end to end and write a JSON result."""

from __future__ import annotations

import json
import math
import sys
from dataclasses import replace

from smmp.errors import SmmpError


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan a problem (task plan, goals, motion) and save the result",
                       description="Plan every action of a problem with a method or a stack file, "
                                   "validate each trajectory, print a summary and write a JSON result. "
                                   "PROBLEM is a folder, its scene.toml, or a name looked up in the current "
                                   "folder, then $SMMP_PROBLEMS, then the shipped problems.")
    p.add_argument("problem", help="problem folder, scene.toml or name (e.g. door_corridor)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--method", default=None, help="named method (see `smmp plugins`); default: akr")
    g.add_argument("--stack", default=None, help="TOML stack file selecting components and parameters")
    p.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    p.add_argument("--start", default=None, metavar="X,Y,YAW", help="robot start base pose instead of a sampled one")
    p.add_argument("--time-budget", type=float, default=None, help="seconds per action (default 30)")
    p.add_argument("--out", default=None, help="write the JSON result here (default: none is written)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def parse_start(text: str | None):
    if text is None:
        return None
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise SmmpError(f"--start: expected X,Y,YAW (three finite numbers), got {text!r}")
    return tuple(vals)


def check_seed(seed: int, what: str = "--seed") -> int:
    if seed < 0:
        raise SmmpError(f"{what}: expected a non-negative integer, got {seed}")
    return seed


def planning_settings(time_budget: float | None):
    from smmp.actions import PlanningSettings

    settings = PlanningSettings()
    if time_budget is None:
        return settings
    if not (time_budget > 0 and math.isfinite(time_budget)):
        raise SmmpError(f"--time-budget: must be positive and finite (seconds), got {time_budget}")
    return replace(settings, time_budget=time_budget)


def run(args) -> int:
    from smmp.outputs import check_output_file, write_atomic
    from smmp.planner import Planner

    seed, start, settings = check_seed(args.seed), parse_start(args.start), planning_settings(args.time_budget)
    out = check_output_file(args.out) if args.out else None  # before planning: a result is never lost
    planner = Planner(args.problem, method=args.method, stack=args.stack, settings=settings)
    for line in planner.stack.warnings:
        print(line, file=sys.stderr)
    if start is not None:
        planner.check_start(start, "--start")
    progress = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    result = planner.plan(seed=seed, start=start, progress=progress)
    print_summary(result)
    if out is not None:
        write_atomic(out, json.dumps(timed_result(planner.problem, result.to_dict()), indent=1))
        print(f"result written to {out}")
    else:
        print("no result file written (give --out FILE to keep the trajectories)")
    return 0 if result.success else 1


def timed_result(problem, doc: dict) -> dict:
    """The result with each successful action's ``duration_s`` (TOPP-RA within the joint
    limits, docs/visualisation.md). Timed after planning: not part of the planning time."""
    from smmp.export import timed_steps, with_durations

    try:
        return with_durations(doc, timed_steps(problem, doc))
    except SmmpError as exc:
        return {**doc, "timing_error": str(exc)}


def print_summary(result) -> None:
    status = "SUCCESS" if result.success else f"FAILED: {result.failure_reason}"
    start = "" if result.start is None else f" start ({result.start[0]:.2f}, {result.start[1]:.2f}, {result.start[2]:.2f})"
    print(f"{result.problem} [{result.method}] seed {result.seed}{start}: {status}")
    for s in result.steps:
        mark = "ok " if s.success else "FAIL"
        t = sum(s.timings.values())
        print(f"  {mark} {str(s.action):<34} {t:6.2f} s  base {s.base_effort_m:5.2f} m  arm {s.arm_effort_rad:5.2f} rad"
              + ("" if s.success else f"  ({s.failure_reason})"))
    print(f"  planning time {result.planning_time_s:.2f} s, base effort {result.base_effort_m:.2f} m, "
          f"arm effort {result.arm_effort_rad:.2f} rad")
