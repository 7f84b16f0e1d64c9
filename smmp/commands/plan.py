"""``smmp plan PROBLEM``: plan one problem folder end to end and write a JSON result."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from smmp.errors import SmmpError


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan a problem folder (task plan, goals, motion) and save the result",
                       description="Plan every action of a problem folder with a method or a stack file, "
                                   "validate each trajectory, print a summary and write a JSON result.")
    p.add_argument("problem", help="problem folder (or its scene.toml)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--method", default=None, help="named method (see `smmp plugins`); default: akr")
    g.add_argument("--stack", default=None, help="TOML stack file selecting components and parameters")
    p.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    p.add_argument("--start", default=None, metavar="X,Y,YAW", help="robot start base pose instead of a sampled one")
    p.add_argument("--time-budget", type=float, default=None, help="seconds per action (default 30)")
    p.add_argument("--out", default=None, help="write the JSON result here")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def load_stack(args, registry):
    from smmp.stack import load_stack_file, method_stack

    if args.stack:
        return load_stack_file(args.stack, registry)
    return method_stack(registry, args.method or "akr")


def parse_start(text: str | None):
    if text is None:
        return None
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3:
        raise SmmpError(f"--start: expected X,Y,YAW (three numbers), got {text!r}")
    return tuple(vals)


def run(args) -> int:
    from smmp.actions import PlanningSettings
    from smmp.orchestrator import plan_problem
    from smmp.problem import load_problem
    from smmp.registry import default_registry
    from smmp.tasks import actions_for

    registry = default_registry()
    stack = load_stack(args, registry)
    problem = load_problem(args.problem)
    settings = PlanningSettings()
    if args.time_budget is not None:
        if args.time_budget <= 0:
            raise SmmpError(f"--time-budget: must be positive, got {args.time_budget}")
        settings.time_budget = args.time_budget
    progress = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    actions, task_plan = actions_for(problem, stack, registry)
    result = plan_problem(problem, stack, registry, seed=args.seed, start=parse_start(args.start),
                          settings=settings, actions=actions, task_plan=task_plan, progress=progress)
    print_summary(result)
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result.to_dict(), indent=1))
        print(f"result written to {out}")
    return 0 if result.success else 1


def print_summary(result) -> None:
    status = "SUCCESS" if result.success else f"FAILED: {result.failure_reason}"
    print(f"{result.problem} [{result.method}] seed {result.seed} start "
          f"({result.start[0]:.2f}, {result.start[1]:.2f}, {result.start[2]:.2f}): {status}")
    for s in result.steps:
        mark = "ok " if s.success else "FAIL"
        t = sum(s.timings.values())
        print(f"  {mark} {s.action:<34} {t:6.2f} s  base {s.base_effort_m:5.2f} m  arm {s.arm_effort_rad:5.2f} rad"
              + ("" if s.success else f"  ({s.failure_reason})"))
    print(f"  planning time {result.planning_time_s:.2f} s, base effort {result.base_effort_m:.2f} m, "
          f"arm effort {result.arm_effort_rad:.2f} rad")
