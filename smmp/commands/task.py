"""``smmp task DOMAIN PROBLEM``: solve any PDDL task with a registered task planner.

Exit status: 0 solved (and the validator accepted the plan), 1 unsolvable, 2 bad input
(malformed PDDL, unknown planner or parameter), 3 timeout, 4 planner error or a plan the
validator rejected.
"""

from __future__ import annotations

import json
import math

from smmp.errors import SmmpError
from smmp.registry import default_registry
from smmp.taskplan import ERROR, SOLVED, TIMEOUT, UNSOLVABLE, TaskPlanResult, create_task_planner

EXIT = {SOLVED: 0, UNSOLVABLE: 1, TIMEOUT: 3, ERROR: 4}
EXIT_INVALID_PLAN = 4


def register(sub) -> None:
    p = sub.add_parser(
        "task", help="solve a PDDL domain + problem with a task planner",
        description="Solve a PDDL task and print the plan and search statistics. Exit status: "
                    "0 solved, 1 unsolvable, 2 bad input, 3 timeout, 4 planner error or invalid plan.")
    p.add_argument("domain", help="PDDL domain file")
    p.add_argument("problem", help="PDDL problem file")
    p.add_argument("--planner", default="fast-downward", help="task planner name (see `smmp plugins`)")
    p.add_argument("--timeout", type=float, default=None, help="time limit in seconds (default: the planner's)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="planner parameter, e.g. --param alias=seq-opt-lmcut (repeatable)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--log", action="store_true", help="also print the engine's log")
    p.set_defaults(func=run)


def parse_params(planner: str, items: list[str]) -> dict:
    """``KEY=VALUE`` strings -> values typed as the planner declares them."""
    comp = default_registry().component("task_planner", planner, "--planner")
    declared = {p.name: p for p in comp.params}
    out = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise SmmpError(f"--param {item!r}: expected KEY=VALUE")
        if key not in declared:
            raise SmmpError(f"--param {key}: unknown parameter of task_planner {planner!r}; "
                            f"allowed: {', '.join(declared) or '(none)'}")
        out[key] = _typed(declared[key].type, raw, f"--param {key}")
    return out


def _typed(kind: str, raw: str, where: str):
    try:
        if kind == "bool":
            low = raw.strip().lower()
            if low not in ("true", "false", "1", "0", "yes", "no"):
                raise ValueError
            return low in ("true", "1", "yes")
        if kind == "int":
            return int(raw)
        if kind == "float":
            return float(raw)
        if kind.startswith("list["):
            parts = [s.strip() for s in raw.split(",") if s.strip()]
            return [float(s) for s in parts] if kind == "list[float]" else parts
    except ValueError:
        raise SmmpError(f"{where}: expected {kind}, got {raw!r}") from None
    return raw


def format_result(res: TaskPlanResult, with_log: bool = False) -> str:
    lines = []
    if res.actions:
        verdict = {True: "valid", False: "INVALID", None: "not validated"}[res.valid]
        lines.append(f"plan ({res.plan_length} actions, {verdict}):")
        width = len(str(res.plan_length))
        lines += [f"  {i:>{width}}. {a}" for i, a in enumerate(res.plan_lines(), 1)]

    def num(v, fmt):
        return "n/a" if v is None else format(v, fmt)

    lines.append(f"status: {res.status}  engine: {res.engine}" + (f"  ({res.message})" if res.message else ""))
    lines.append(f"plan length: {res.plan_length}  search time: {num(res.search_time, '.4f')} s  "
                 f"expanded: {num(res.expanded, 'd')}  generated: {num(res.generated, 'd')}  "
                 f"total time: {res.total_time:.2f} s")
    for st in res.stages:
        lines.append(f"stage {st.name}: {'solved' if st.solved else 'no plan'}  "
                     f"search time: {num(st.search_time, '.4f')} s  expanded: {num(st.expanded, 'd')}  "
                     f"generated: {num(st.generated, 'd')}")
    lines += [f"note: {n}" for n in res.notes]
    if with_log and res.log:
        lines += ["--- engine log ---", res.log.rstrip()]
    return "\n".join(lines)


def exit_status(res: TaskPlanResult) -> int:
    if res.status == SOLVED and res.valid is False:
        return EXIT_INVALID_PLAN
    return EXIT[res.status]


def run(args) -> int:
    params = parse_params(args.planner, args.param)
    if args.timeout is not None and not (args.timeout > 0 and math.isfinite(args.timeout)):
        raise SmmpError(f"--timeout: must be positive and finite (seconds), got {args.timeout:g}")
    planner = create_task_planner(args.planner, params, where=f"--planner {args.planner}")
    res = planner.solve(args.domain, args.problem, timeout=args.timeout)
    if args.json:
        print(json.dumps(res.to_dict(with_log=args.log), indent=2))
    else:
        print(format_result(res, with_log=args.log))
    return exit_status(res)
