"""One task-planning call through Unified Planning, run inside an isolated worker process.

:func:`solve_here` parses the PDDL (:mod:`.pddl`), optionally grounds it with UP's own
grounder, calls the UP engine, maps the plan back to the user's lifted actions, validates it
with UP's sequential plan validator and reads search statistics from the engine's log. It
assumes the process's working directory is private to this call (see :mod:`.isolation`):
Fast Downward writes ``output.sas`` into the CWD.
"""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass

from smmp.taskplan import ERROR, SOLVED, TIMEOUT, UNSOLVABLE, TaskPlanResult

from smmp_taskplan.pddl import contradictory_init, read_problem, unsolvable_on_its_face
from smmp_taskplan.stats import parse_enhsp_log, parse_fast_downward_log

#: How the problem reaches the engine: "auto" grounds in UP when the problem has disjunctive
#: preconditions or equalities (Fast Downward's translator splits disjunctions before it
#: grounds, which explodes on schematic equalities), "up" always, "engine" never.
GROUNDING = ("auto", "up", "engine")

_current_engine = None  # the UP engine of the running call, so a SIGTERM can stop its process


@dataclass(frozen=True)
class EngineSpec:
    """Which UP engine to run, with which UP parameters, and how to read its log."""

    up_name: str
    up_params: tuple[tuple[str, object], ...] = ()
    log_format: str = "fast-downward"  # or "enhsp"
    grounding: str = "auto"
    validate: bool = True


def _stop_engine(signum, frame):  # pragma: no cover - exercised only on a hard kill
    proc = getattr(_current_engine, "_process", None)
    if proc is not None and proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # UP starts engines in their own session
        except OSError:
            pass
    os._exit(124)


def install_stop_handler() -> None:
    signal.signal(signal.SIGTERM, _stop_engine)


def _needs_up_grounding(problem, grounding: str) -> bool:
    if grounding == "up":
        return True
    if grounding == "engine":
        return False
    kind = problem.kind
    return kind.has_disjunctive_conditions() or kind.has_equalities()


def ground_if_needed(problem, grounding: str, engine_name: str, notes: list[str]):
    """``(problem to hand to the engine, map back to the original's actions or None)``.

    Grounds in UP when :data:`GROUNDING` mode ``grounding`` asks for it, noting so in ``notes``.
    """
    from unified_planning.engines import CompilationKind
    from unified_planning.shortcuts import Compiler

    if not _needs_up_grounding(problem, grounding):
        return problem, None
    with Compiler(name="up_grounder") as grounder:
        grounded = grounder.compile(problem, CompilationKind.GROUNDING)
    notes.append(f"grounded with the UP grounder ({len(grounded.problem.actions)} ground actions) "
                 f"before {engine_name}")
    return grounded.problem, grounded.map_back_action_instance


def facial_verdict(problem, problem_path: str, target=None) -> str:
    """Why the task is unsolvable on its face (contradictory initial state or goal, no
    action; ``target``: the problem after UP grounding, whose actions may all be gone), or ""."""
    why = contradictory_init(problem_path) or unsolvable_on_its_face(problem)
    if not why and target is not None and target is not problem:
        why = unsolvable_on_its_face(target)
        if why:
            why = f"after grounding, {why} (no ground action is applicable)" if not target.actions else why
    return why


def validate_plan(problem, plan) -> tuple[bool, str]:
    """``(valid, message)``: UP's sequential plan validator on ``plan`` for ``problem``."""
    from unified_planning.shortcuts import PlanValidator

    with PlanValidator(name="sequential_plan_validator") as validator:
        check = validator.validate(problem, plan)
    valid = check.status.name == "VALID"
    return valid, "" if valid else f"plan rejected by the validator: {check.reason or check.status.name}"


def _status(up_status) -> str:
    from unified_planning.engines import PlanGenerationResultStatus as S

    if up_status in (S.SOLVED_SATISFICING, S.SOLVED_OPTIMALLY):
        return SOLVED
    if up_status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY):
        return UNSOLVABLE
    if up_status == S.TIMEOUT:
        return TIMEOUT
    return ERROR


def solve_here(spec: EngineSpec, domain_path: str, problem_path: str, timeout: float) -> TaskPlanResult:
    """Plan in this process. Raises :class:`SmmpError` for malformed PDDL."""
    global _current_engine
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    get_environment().credits_stream = None
    start = time.perf_counter()
    problem, notes = read_problem(domain_path, problem_path)
    engine_name = spec.up_name

    why = facial_verdict(problem, problem_path)
    target, back = (problem, None) if why else ground_if_needed(problem, spec.grounding, engine_name, notes)
    why = why or facial_verdict(problem, problem_path, target)
    if why:
        return TaskPlanResult(UNSOLVABLE, engine=engine_name, total_time=time.perf_counter() - start,
                              message=f"unsolvable: {why}", notes=notes)

    remaining = timeout - (time.perf_counter() - start)
    if remaining <= 0:
        return TaskPlanResult(TIMEOUT, engine=engine_name, total_time=time.perf_counter() - start,
                              message=f"time limit of {timeout:g} s reached before search", notes=notes)
    try:
        with OneshotPlanner(name=spec.up_name, params=dict(spec.up_params)) as planner:
            _current_engine = planner
            if not planner.supports(target.kind):
                return TaskPlanResult(
                    ERROR, engine=engine_name, total_time=time.perf_counter() - start, notes=notes,
                    message=f"{engine_name} does not support this problem's features "
                            f"({', '.join(sorted(_features(target.kind)))})")
            res = planner.solve(target, timeout=remaining)
    finally:
        _current_engine = None
    log = "\n".join(m.message for m in res.log_messages or ())
    stats = parse_enhsp_log(log) if spec.log_format == "enhsp" else parse_fast_downward_log(log)
    status = _status(res.status)

    actions, valid, message = (), None, ""
    plan = res.plan if status == SOLVED else None
    if plan is not None:
        if back is not None:
            plan = plan.replace_action_instances(back)
        actions = tuple((a.action.name, tuple(str(p) for p in a.actual_parameters)) for a in plan.actions)
        if spec.validate:
            valid, message = validate_plan(problem, plan)
    elif status == UNSOLVABLE:
        message = ("no plan exists (proven)" if res.status.name == "UNSOLVABLE_PROVEN"
                   else "no plan found (the engine is incomplete; not proven unsolvable)")
    elif status == TIMEOUT:
        message = f"time limit of {timeout:g} s reached"
    elif status == ERROR:
        message = f"{engine_name} returned {res.status.name}"
    return TaskPlanResult(
        status=status, actions=actions, engine=engine_name,
        search_time=stats.get("search_time"), total_time=time.perf_counter() - start,
        expanded=stats.get("expanded"), generated=stats.get("generated"),
        evaluated=stats.get("evaluated"), valid=valid, message=message, notes=notes, log=log)


def _features(kind) -> list[str]:
    return [f for f in kind.features]
