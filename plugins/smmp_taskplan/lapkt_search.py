"""One task-planning call with a LAPKT planner (Lipovetzky, Ramirez, Muise, Singh), run inside
an isolated worker process (:mod:`.isolation`).

:func:`solve_with_lapkt` parses the PDDL with Unified Planning (:mod:`.pddl`, so errors and
the ``:derived-predicates`` handling are those of every other planner), grounds it in UP
when needed (:func:`.engine.ground_if_needed`) and writes the problem UP read into the
private working directory. :mod:`.lapkt_run`, a fresh Python process started there, hands it
to LAPKT through its Python API (Tarski front end, clingo grounding, ``setup()``,
``solve()``). The plan LAPKT writes is mapped back to the user's actions through the names
UP's writer gave, and checked with UP's sequential plan validator; the search statistics
per stage come from LAPKT's log (:func:`.stats.parse_lapkt_log`).

Everything LAPKT writes stays in the working directory, which :mod:`.isolation` makes private
and removes: its log and plan files, its prints (file descriptors 1 and 2 of the search
process point at a file there) and Tarski's temporary files (``TMPDIR`` is that directory).
LAPKT's ``solve()`` cannot be interrupted from inside, so the time limit is kept by killing
the search process, whose statistics so far are still read from its log.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from smmp.taskplan import ERROR, SOLVED, TIMEOUT, UNSOLVABLE, SearchStage, TaskPlanResult

from smmp_taskplan.engine import facial_verdict, ground_if_needed, validate_plan
from smmp_taskplan.lapkt_run import ERROR_FILE, UNREACHABLE_EXIT
from smmp_taskplan.pddl import read_problem
from smmp_taskplan.stats import parse_lapkt_log

#: The Python packages a LAPKT planner needs (import names), and how to install them.
MODULES = ("lapkt", "tarski", "clingo")
INSTALL = "pip install lapkt tarski clingo (in a source checkout: pip install -e \".[lapkt]\")"


@dataclass(frozen=True)
class Search:
    """One LAPKT planner offered by the ``siw-bfsf`` component."""

    planner_class: str          # class in ``lapkt.planner``
    stages: tuple[str, ...]     # names of its stages, in the order LAPKT runs them
    complete: bool              # True: no plan means the search space was exhausted
    log_file: bool              # True: statistics go to its log file, else to stdout


SEARCHES = {
    "siw-bfsf": Search("SIW_PLUS_BFS_F_Planner", ("SIW+", "BFS(f)"), True, True),
    "bfws": Search("BFWS", ("BFWS",), False, False),
    "bfsf": Search("BFS_f_Planner", ("BFS(f)",), True, False),
    "siw": Search("SIW_Planner", ("SIW",), False, False),
    "siw+": Search("SIW_Plus_Planner", ("SIW+",), False, False),
}

#: BFWS variants of lapkt 0.2.1 that solved a rearrangement instance here (the ``-OLC``,
#: ``-Iter`` and ``-landmarks`` ones return at once without a plan in that release).
BFWS_VARIANTS = ("BFWS-f5", "BFWS-goalcount-only", "k-BFWS", "k-C-BFWS", "k-M-BFWS", "1-BFWS",
                 "1-C-BFWS", "POLY-BFWS", "DUAL-BFWS", "DUAL-C-BFWS")

OUTPUT = "lapkt.out"   # LAPKT's stdout and stderr
LOG = "lapkt.log"      # the log file of planners that write one
PLAN = "plan.ipc"
DOMAIN, PROBLEM = "domain.pddl", "problem.pddl"  # the problem as UP read it


@dataclass(frozen=True)
class LapktSpec:
    """Which LAPKT search to run and how (the ``siw-bfsf`` component's parameters)."""

    search: str = "siw-bfsf"
    bfws: str = "BFWS-f5"
    iw_bound: int | None = None     # None: LAPKT's default for the planner
    max_novelty: int | None = None
    grounding: str = "auto"
    validate: bool = True

    @property
    def engine(self) -> str:
        return f"lapkt {self.bfws if self.search == 'bfws' else self.search}"

    def stage_names(self) -> tuple[str, ...]:
        return (self.bfws,) if self.search == "bfws" else SEARCHES[self.search].stages


def _read(name: str) -> str:
    try:
        return Path(name).read_text(errors="replace")
    except FileNotFoundError:
        return ""


def _plan_steps(text: str) -> list[tuple[str, list[str]]]:
    steps = []
    for line in text.splitlines():
        line = line.split(";", 1)[0].strip()
        if line.startswith("(") and line.endswith(")"):
            name, *args = line[1:-1].split()
            steps.append((name, args))
    return steps


def _to_up_plan(steps, writer, back):
    from unified_planning.plans import ActionInstance, SequentialPlan

    plan = SequentialPlan([ActionInstance(writer.get_item_named(name),
                                          [writer.get_item_named(a) for a in args])
                           for name, args in steps])
    return plan.replace_action_instances(back) if back is not None else plan


def _options(spec: LapktSpec) -> dict:
    """Attributes to set on LAPKT's planner object."""
    out = {"log_filename": LOG, "plan_filename": PLAN}
    if spec.search == "bfws":
        out["search"] = spec.bfws
    out.update({k: v for k, v in (("iw_bound", spec.iw_bound), ("max_novelty", spec.max_novelty))
                if v is not None})
    return out


def _run_lapkt(spec: LapktSpec, remaining: float) -> tuple[str, int | None]:
    """Run :mod:`.lapkt_run` here; ``("", exit code)`` or ``("timeout", None)``.

    While it runs, a SIGTERM to this worker (its hard time limit) takes the search down too.
    """
    cmd = [sys.executable, "-m", "smmp_taskplan.lapkt_run", SEARCHES[spec.search].planner_class,
           json.dumps(_options(spec))]
    env = dict(os.environ, TMPDIR=os.getcwd())  # Tarski's grounder leaves temporary files
    with open(OUTPUT, "wb") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                cwd=os.getcwd(), env=env, start_new_session=True)

    def stop(signum, frame):  # pragma: no cover - only on a hard kill of the worker
        _kill(proc)
        os._exit(124)

    old = signal.signal(signal.SIGTERM, stop)
    try:
        return "", proc.wait(timeout=remaining)
    except subprocess.TimeoutExpired:
        _kill(proc)
        return "timeout", None
    finally:
        _kill(proc)
        signal.signal(signal.SIGTERM, old)


def _kill(proc) -> None:
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except OSError:
            pass
        proc.wait()


def _sum(values):
    known = [v for v in values if v is not None]
    return sum(known) if known else None


def solve_with_lapkt(spec: LapktSpec, domain_path: str, problem_path: str, timeout: float) -> TaskPlanResult:
    """Plan in this process (whose CWD must be private to the call). Raises :class:`SmmpError`
    for malformed PDDL."""
    from unified_planning.io import PDDLWriter
    from unified_planning.shortcuts import get_environment

    get_environment().credits_stream = None
    start = time.perf_counter()
    engine_name = spec.engine
    problem, notes = read_problem(domain_path, problem_path)
    why = facial_verdict(problem, problem_path)
    target, back = (problem, None) if why else ground_if_needed(problem, spec.grounding, engine_name, notes)
    why = why or facial_verdict(problem, problem_path, target)

    def result(status, message, log="", **kw):
        return TaskPlanResult(status, engine=engine_name, total_time=time.perf_counter() - start,
                              message=message, notes=notes, log=log, **kw)

    if why:
        return result(UNSOLVABLE, f"unsolvable: {why}")

    writer = PDDLWriter(target)
    writer.write_domain(DOMAIN)
    writer.write_problem(PROBLEM)
    search = SEARCHES[spec.search]
    remaining = timeout - (time.perf_counter() - start)
    outcome, code = _run_lapkt(spec, remaining) if remaining > 0 else ("timeout", None)
    log = _read(OUTPUT) + (("\n--- " + LOG + " ---\n" + _read(LOG)) if search.log_file else "")
    if code == UNREACHABLE_EXIT:
        return result(UNSOLVABLE, "unsolvable: LAPKT's grounder (Tarski) proved the goal unreachable "
                                  "(relaxed reachability)", log)
    if code == 3:
        return result(ERROR, f"LAPKT's grounder (Tarski) failed: {_read(ERROR_FILE)}", log)
    if code not in (0, None):
        last = (log.strip().splitlines() or ["no output"])[-1]
        return result(ERROR, f"LAPKT exited with status {code}: {last[:200]}", log)

    parsed = parse_lapkt_log(_read(LOG) if search.log_file else _read(OUTPUT))
    names = spec.stage_names()
    stages = tuple(SearchStage(name=names[i] if i < len(names) else f"stage {i + 1}",
                               solved=st["plan_cost"] is not None, search_time=st["search_time"],
                               expanded=st["expanded"], generated=st["generated"])
                   for i, st in enumerate(parsed))
    stats = dict(stages=stages, search_time=_sum(st.search_time for st in stages),
                 expanded=_sum(st.expanded for st in stages), generated=_sum(st.generated for st in stages))
    if outcome == "timeout":
        return result(TIMEOUT, f"time limit of {timeout:g} s reached", log, **stats)
    if not any(st.solved for st in stages):
        message = ("no plan found (the search space was exhausted)" if search.complete
                   else "no plan found (the engine is incomplete; not proven unsolvable)")
        return result(UNSOLVABLE, message, log, **stats)
    try:
        plan = _to_up_plan(_plan_steps(_read(PLAN)), writer, back)
    except Exception as exc:  # noqa: BLE001 - a plan naming things UP did not write
        return result(ERROR, f"LAPKT's plan could not be read back: {type(exc).__name__}: {exc}", log, **stats)
    actions = tuple((a.action.name, tuple(str(p) for p in a.actual_parameters)) for a in plan.actions)
    valid, message = validate_plan(problem, plan) if spec.validate else (None, "")
    return result(SOLVED, message, log, actions=actions, valid=valid, **stats)
