"""Benchmark runs: problems x stacks x seeded trials, kept on disk trial by trial.

Every finished trial is appended to ``trials.jsonl`` (one JSON object per line) and its
full result (with trajectories) written under ``results/``; a re-run with the same output
folder skips the trials already there under the same configuration (:func:`trial_config`),
so an interrupted run loses nothing and a changed one is re-planned. Trials run in worker
processes (:mod:`smmp.executors`): one that crashes is a failed trial of kind ``crash``,
not re-run unless asked. Trials with the same seed start from the same sampled base pose
whatever the stack, so methods are compared on identical starts.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable, Mapping

from smmp.errors import SmmpError
from smmp.motion import Failure
from smmp.outputs import write_atomic

if TYPE_CHECKING:
    from smmp.actions import PlanningSettings
    from smmp.executors import Executor
    from smmp.registry import Registry
    from smmp.stack import Stack

TRIALS_FILE = "trials.jsonl"
TORN_SUFFIX = ".torn"  # lines of trials.jsonl that were cut short, moved aside
SUMMARY_FIELDS = ["problem", "method", "config", "trials", "successes", "success_rate", "success_ci_low",
                  "success_ci_high", "time_median_s", "time_median_ci_low", "time_median_ci_high", "time_p90_s",
                  "base_effort_median_m", "arm_effort_median_rad", "fallback_trials", "failures"]
#: One flat line per trial (trials.csv).
TRIAL_FIELDS = ["problem", "method", "config", "seed", "start_x", "start_y", "start_yaw", "success", "failure",
                "failure_kind", "failure_reason", "planning_time_s", "base_effort_m", "arm_effort_rad", "actions",
                "steps_succeeded", "fallbacks", "task_plan_time_s", "problem_hash"]


#: What each part of a trial's configuration (:func:`trial_config`) covers, in words.
CONFIG_PARTS = {
    "stack": "the stack's components or parameters",
    "problem": "the problem folder's contents",
    "smmp": "the smmp version",
    "plugins": "the versions of the stack's plugins",
    "settings": "the planning settings (time budget, goal tries, ...)",
}


def _digest(data) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=list)
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def trial_config(problem_hash: str, stack: Stack, settings: PlanningSettings, seed: int,
                 registry: Registry) -> dict[str, str]:
    """Everything that determines a trial: ``{part: value}`` for the resolved stack (every
    component and parameter, not its name), the problem folder's content hash
    (:func:`smmp.locate.scene_hash`), the smmp version, the distributions of the plugins
    providing the stack's components and the planning settings; ``hash`` over those parts
    (the configuration a table groups by, the same for every seed) and ``trial`` over the
    hash and the seed (what a resumed run compares)."""
    from smmp import __version__

    dists = {registry.distribution(registry.component(kind, choice.name).plugin)
             for kind, choice in stack.choices.items()}
    parts = {"stack": _digest({k: v for k, v in stack.to_dict().items() if k != "name"}),
             "problem": problem_hash, "smmp": __version__,
             "plugins": ", ".join(sorted(d for d in dists if d and not d.startswith("smmp "))),
             "settings": _digest(dataclasses.asdict(settings))}
    config = _digest(parts)
    return {"hash": config, "trial": _digest({"config": config, "seed": seed}), **parts}


def _config(row: Mapping) -> Mapping:
    config = row.get("config")
    return config if isinstance(config, dict) else {}


def config_hash(row: Mapping) -> str:
    """The configuration a trials.jsonl row was planned under ("" for rows of an older smmp)."""
    return str(_config(row).get("hash", ""))


def trial_hash(row: Mapping) -> str:
    """The configuration hash of a row together with its seed ("" for rows of an older smmp)."""
    return str(_config(row).get("trial", ""))


def config_changes(old: Mapping, new: Mapping) -> str:
    """In words, which parts of a trial's configuration differ between ``old`` and ``new``."""
    if "hash" not in old:
        return "the old rows record no configuration (written by an older smmp)"
    changed = [what for part, what in CONFIG_PARTS.items() if old.get(part) != new.get(part)]
    return ", ".join(changed) or "the configuration hash"


@dataclass(frozen=True)
class Trial:
    problem: str  # folder path
    stack_name: str
    seed: int
    name: str = ""  # the problem's name (scene.toml ``name``); default: the folder's name
    config: Mapping[str, str] = field(default_factory=dict, hash=False)  # trial_config(...)

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.name or Path(self.problem).name, self.stack_name, self.seed)

    @property
    def config_hash(self) -> str:
        return str(self.config.get("hash", ""))

    @property
    def trial_hash(self) -> str:
        return str(self.config.get("trial", ""))


def row_key(row) -> tuple[str, str, int] | None:
    """(problem, method, seed) of a trials.jsonl row; None when it is not a trial row."""
    if not isinstance(row, dict):
        return None
    problem, method, seed = row.get("problem"), row.get("method"), row.get("seed")
    if not isinstance(problem, str) or not isinstance(method, str) or isinstance(seed, bool) \
            or not isinstance(seed, int):
        return None
    return (problem, method, seed)


def _parse_lines(data: bytes) -> tuple[list[bytes], list[bytes]]:
    """(whole trial lines, torn or unreadable lines) of trials.jsonl's bytes; a last line
    without its newline is torn even when it happens to parse."""
    lines = data.split(b"\n")
    tail = lines.pop()  # b"" when the file ends with a newline
    good, bad = [], [tail] if tail.strip() else []
    for line in lines:
        if not line.strip():
            continue
        try:
            ok = row_key(json.loads(line)) is not None
        except (ValueError, UnicodeDecodeError):
            ok = False
        (good if ok else bad).append(line)
    return good, bad


def _torn_trial(line: bytes) -> str:
    """Which trial a torn line was, when its start says so."""
    text = line.decode("utf-8", "replace")
    found = [re.search(rf'"{k}": ("[^"]*"|\d+)', text) for k in ("problem", "method", "seed")]
    if all(found):
        problem, method, seed = (m.group(1).strip('"') for m in found)
        return f"{problem} {method} seed {seed}"
    return ""


def repair_trials(out_dir: Path) -> str:
    """Make ``trials.jsonl`` whole: torn or unreadable lines (a crash mid-write) are moved to
    ``trials.jsonl.torn`` and the file rewritten atomically without them, so their trials
    run again. Returns the one line to say ("" when nothing was wrong)."""
    path = out_dir / TRIALS_FILE
    if not path.exists():
        return ""
    good, bad = _parse_lines(path.read_bytes())
    if not bad:
        return ""
    torn = path.with_name(path.name + TORN_SUFFIX)
    with open(torn, "ab") as fh:
        fh.write(b"".join(line + b"\n" for line in bad))
        fh.flush()
        os.fsync(fh.fileno())
    write_atomic(path, b"".join(line + b"\n" for line in good))
    known = list(dict.fromkeys(t for t in map(_torn_trial, bad) if t))
    which = (", ".join(known[:3]) + (", ..." if len(known) > 3 else "")) if known else "their trials"
    kept = len({row_key(json.loads(line)) for line in good})
    return f"repaired {path}: {len(bad)} torn line(s) moved to {torn}; {which} will run again ({kept} trials kept)"


def load_rows(out_dir: Path) -> list[dict]:
    """The trial rows of ``trials.jsonl``, one per (problem, method, seed, configuration
    hash) (the last written wins); torn lines are skipped (:func:`repair_trials` moves them
    aside). Rows of other configurations of a trial stay: filter by :func:`config_hash`."""
    path = out_dir / TRIALS_FILE
    rows: dict[tuple, dict] = {}
    if path.exists():
        for line in _parse_lines(path.read_bytes())[0]:
            row = json.loads(line)
            rows[(*row_key(row), config_hash(row))] = row
    return list(rows.values())


def is_crash(row: Mapping) -> bool:
    return row.get("failure") == Failure.CRASH.value


def plan_resume(trials: Iterable[Trial], rows: list[dict],
                retry_crashed: bool = False) -> tuple[list[Trial], int, list[str]]:
    """(the trials to run, how many are done, what to say): a trial is done when a row of
    its key has its configuration hash (a crashed one too, unless ``retry_crashed``); a
    trial whose rows all have another configuration is re-planned, and the lines say how
    many of which stack, and what changed."""
    by_key: dict[tuple, list[dict]] = {}
    for r in rows:
        by_key.setdefault(row_key(r), []).append(r)
    todo, done, changed, crashes = [], 0, {}, 0
    for t in trials:
        old = by_key.get(t.key, [])
        same = [r for r in old if trial_hash(r) == t.trial_hash]
        if same:
            crashes += is_crash(same[-1])
            if not (retry_crashed and is_crash(same[-1])):
                done += 1
                continue
        todo.append(t)
        if old and not same:
            why = config_changes(_config(old[-1]), t.config)
            changed[(t.stack_name, why)] = changed.get((t.stack_name, why), 0) + 1
    notes = [f"{n} trial(s) of stack {name} re-planned: configuration changed ({why})"
             for (name, why), n in changed.items()]
    if crashes:
        notes.append(f"{crashes} crashed trial(s) run again (--retry-crashed)" if retry_crashed else
                     f"{crashes} crashed trial(s) kept as crashes, not run again (--retry-crashed runs them)")
    return todo, done, notes


def summary_row(result: dict) -> dict:
    """The per-trial line of ``trials.jsonl``: everything but the trajectories."""
    row = {k: v for k, v in result.items() if k != "steps"}
    row["steps"] = [{k: v for k, v in s.items() if k != "trajectory"} for s in result["steps"]]
    row["step_success"] = [s["success"] for s in result["steps"]]
    return row


def failed_trial(trial: Trial, reason: str, kind: str = "error", traceback: str = "") -> dict:
    """The result of a trial that ended before a plan result existed (bad input, an
    exception outside the components, a crashed process)."""
    out = {"problem": trial.key[0], "method": trial.stack_name, "seed": trial.seed, "start": None,
           "success": False, "failure": kind, "failure_kind": kind, "failure_reason": reason,
           "planning_time_s": 0.0, "base_effort_m": 0.0, "arm_effort_rad": 0.0, "actions": [], "fallbacks": [],
           "steps": []}
    return {**out, "traceback": traceback} if traceback else out


def run_trial(trial: Trial, stack_spec: dict, settings: PlanningSettings) -> dict:
    """Run one trial (in this or a worker process) through :class:`smmp.Planner`; returns
    the full result dict. Whatever it raises ends it as a failed trial of kind ``error``,
    the traceback in its result."""
    from smmp.orchestrator import component_error
    from smmp.planner import Planner
    from smmp.registry import default_registry
    from smmp.stack import Stack, stack_from_dict

    registry = default_registry()
    stack = stack_from_dict(stack_spec["data"], registry, stack_spec["where"])
    try:
        planner = Planner(trial.problem, stack=Stack(trial.stack_name, stack.choices), settings=settings,
                          registry=registry)
        return planner.plan(seed=trial.seed).to_dict()
    except SmmpError as exc:  # e.g. a refiner that needs what the problem lacks: a failed trial, not a crash
        return failed_trial(trial, str(exc))
    except Exception as exc:  # e.g. a task planner that raised
        text, tb = component_error(exc)
        return failed_trial(trial, text, traceback=tb)


def path_segment(name: str) -> str:
    """``name`` as one folder name: a path separator in it (a preset's ``l=0 w/o DS``) would
    nest folders, so it is written ``_``; ``.``, ``..`` and the empty name get a ``_`` in front."""
    segment = name.replace("/", "_").replace("\\", "_")
    return f"_{segment}" if segment in ("", ".", "..") else segment


def _store(out_dir: Path, trial: Trial, result: dict) -> dict:
    result = {**result, "config": dict(trial.config)}
    row = summary_row(result)
    detail = (out_dir / "results" / path_segment(row["problem"]) / path_segment(row["method"])
              / f"seed-{row['seed']}.json")
    write_atomic(detail, json.dumps(result))
    append_row(out_dir / TRIALS_FILE, row)
    return row


def append_row(path: Path, row: dict) -> None:
    """One whole line per trial: a single ``write`` in append mode, then fsync."""
    line = (json.dumps(row) + "\n").encode("utf-8")
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        written = os.write(fd, line)
        if written != len(line):  # pragma: no cover - a full disk; the next run repairs the line
            raise OSError(f"{path}: short write ({written} of {len(line)} bytes)")
        os.fsync(fd)
    finally:
        os.close(fd)


def run_benchmark(trials: Iterable[Trial], stacks: dict[str, dict], out_dir: Path, jobs: int = 1,
                  settings: PlanningSettings | None = None,
                  progress: Callable[[str], None] | None = None, executor: Executor | None = None,
                  retry_crashed: bool = False) -> list[dict]:
    """Run the trials not yet in ``out_dir`` with ``settings`` (default: the defaults) on
    ``executor`` (default: ``jobs`` local worker processes); returns the rows of the newly
    finished ones, written to ``trials.jsonl`` as each arrives."""
    from smmp.executors import Job, LocalPool

    if settings is None:
        from smmp.actions import PlanningSettings

        settings = PlanningSettings()
    out_dir.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda m: None)
    repaired = repair_trials(out_dir)
    if repaired:
        say(repaired)
    todo, done, notes = plan_resume(trials, load_rows(out_dir), retry_crashed)
    total = len(todo)
    rows: list[dict] = []
    if done:
        say(f"resuming: {done} trials already in {out_dir / TRIALS_FILE}, {total} to run")
    for note in notes:
        say(note)
    t0 = time.perf_counter()

    def report(row):
        rows.append(row)
        n = len(rows)
        eta = (time.perf_counter() - t0) / n * (total - n)
        mark = "ok" if row["success"] else f"FAIL ({row['failure_reason'][:70]})"
        say(f"[{n}/{total}] {row['problem']} {row['method']} seed {row['seed']}: "
            f"{row['planning_time_s']:.2f} s {mark}  (eta {eta:.0f} s)")

    if not todo:
        return rows
    executor = executor or LocalPool(min(jobs, len(todo)))
    for job, result in executor.run(Job(t, stacks[t.stack_name], settings) for t in todo):
        report(_store(out_dir, job.trial, result))
    return rows


def _median(xs):
    return statistics.median(xs) if xs else float("nan")


def _p90(xs):
    if not xs:
        return float("nan")
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.9 * (len(xs) - 1))))]


def _fallback_verbs(row: dict) -> list[str]:
    """The verbs of the actions of ``row`` that used a documented fallback, once each."""
    return list(dict.fromkeys(f.get("verb", "?") for f in row.get("fallbacks") or [] if isinstance(f, dict)))


def _failure_kinds(rows: list[dict]) -> dict[str, int]:
    """How many of ``rows`` failed with each ``failure_kind``, and how many used a documented
    fallback in each verb (``VERB: fallback``, successes too), in order of first appearance."""
    kinds: dict[str, int] = {}
    for r in rows:
        labels = [] if r["success"] else [r.get("failure_kind") or "unknown"]
        for key in labels + [f"{verb}: fallback" for verb in _fallback_verbs(r)]:
            kinds[key] = kinds.get(key, 0) + 1
    return kinds


def config_label(method: str, config: str) -> str:
    """The table's name of one configuration of ``method`` when it has several."""
    return f"{method} @{config.removeprefix('sha256:')[:8] or 'unhashed'}"


def summarise(rows: list[dict]) -> list[dict]:
    """One row per (problem, method, configuration hash): success rate with its 95 % Wilson
    interval, median planning time with its 95 % bootstrap interval (seeded), p90, median
    efforts over successes, failure kinds. Rows of two configurations never mix: a name
    with several in ``rows`` gets one line per configuration, labelled ``NAME @HASH``
    (:func:`config_label`)."""
    from smmp.stats import bootstrap_median_interval, wilson_interval

    groups: dict[tuple[str, str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["problem"], r["method"], config_hash(r)), []).append(r)
    configs: dict[tuple[str, str], int] = {}
    for problem, method, _ in groups:
        configs[(problem, method)] = configs.get((problem, method), 0) + 1
    out = []
    for (problem, name, config), rs in groups.items():
        several = configs[(problem, name)]
        method = config_label(name, config) if several > 1 else name
        ok = [r for r in rs if r["success"]]
        times = [r["planning_time_s"] for r in rs]
        reasons = _failure_kinds(rs)
        out.append({
            "problem": problem, "method": method, "config": config, "configurations": several,
            "trials": len(rs), "successes": len(ok),
            "success_rate": len(ok) / len(rs),
            **dict(zip(("success_ci_low", "success_ci_high"), wilson_interval(len(ok), len(rs)))),
            "time_median_s": _median(times),
            **dict(zip(("time_median_ci_low", "time_median_ci_high"), bootstrap_median_interval(times))),
            "time_p90_s": _p90(times),
            "base_effort_median_m": _median([r["base_effort_m"] for r in ok]),
            "arm_effort_median_rad": _median([r["arm_effort_rad"] for r in ok]),
            "fallback_trials": sum(bool(_fallback_verbs(r)) for r in rs),
            "failures": ", ".join(f"{k} x{v}" for k, v in sorted(reasons.items(), key=lambda kv: -kv[1])),
        })
    return sorted(out, key=lambda r: (r["problem"], r["method"]))


def format_table(summary: list[dict]) -> str:
    """The Markdown table of :func:`summarise`; a note under it when a name has several
    configurations."""
    head = ("| problem | method | trials | success [95% CI] | time median (s) [95% CI] | time p90 (s) "
            "| base effort (m) | arm effort (rad) | failures |\n|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for s in summary:
        lines.append(f"| {s['problem']} | {s['method']} | {s['trials']} | {100 * s['success_rate']:.0f}% "
                     f"[{100 * s['success_ci_low']:.0f}, {100 * s['success_ci_high']:.0f}] "
                     f"| {s['time_median_s']:.2f} [{s['time_median_ci_low']:.2f}, {s['time_median_ci_high']:.2f}] "
                     f"| {s['time_p90_s']:.2f} | {s['base_effort_median_m']:.2f} "
                     f"| {s['arm_effort_median_rad']:.2f} | {s['failures']} |")
    if any(s.get("configurations", 1) > 1 for s in summary):
        lines.append("\nNAME @HASH: rows of one name planned under several configurations (stack, problem, "
                     "settings or versions), one line each; they are never pooled.")
    return "\n".join(lines)


def trial_line(row: dict) -> dict:
    """The flat trials.csv line of a trials.jsonl row (:data:`TRIAL_FIELDS`)."""
    start = row.get("start") or [None, None, None]
    return {
        "problem": row["problem"], "method": row["method"], "config": config_hash(row), "seed": row["seed"],
        "start_x": start[0], "start_y": start[1], "start_yaw": start[2], "success": bool(row["success"]),
        "failure": row.get("failure") or "", "failure_kind": row.get("failure_kind") or "",
        "failure_reason": row.get("failure_reason") or "", "planning_time_s": row.get("planning_time_s", 0.0),
        "base_effort_m": row.get("base_effort_m", 0.0), "arm_effort_rad": row.get("arm_effort_rad", 0.0),
        "actions": "; ".join(row.get("actions") or []),
        "steps_succeeded": sum(bool(s) for s in row.get("step_success") or []),
        "fallbacks": len(row.get("fallbacks") or []),
        "task_plan_time_s": (row.get("task_plan") or {}).get("time_s", ""),
        "problem_hash": row.get("problem_hash", ""),
    }


def summarise_families(rows: list[dict], family_of: dict[str, str]) -> list[dict]:
    """One row per (scene family, method) over the generated scenes ``family_of`` names
    (problem name -> family): scenes, successes, median planning time, failure kinds."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        if r["problem"] in family_of:
            groups.setdefault((family_of[r["problem"]], r["method"]), []).append(r)
    out = []
    for (family, method), rs in sorted(groups.items()):
        kinds = _failure_kinds(rs)
        out.append({"family": family, "method": method, "scenes": len({r["problem"] for r in rs}),
                    "successes": sum(bool(r["success"]) for r in rs), "trials": len(rs),
                    "time_median_s": _median([r["planning_time_s"] for r in rs]),
                    "failures": ", ".join(f"{k} x{v}" for k, v in sorted(kinds.items(), key=lambda kv: (-kv[1], kv[0])))})
    return out


def format_family_table(summary: list[dict]) -> str:
    lines = ["| family | method | scenes | success | time median (s) | failures |", "|---|---|---|---|---|---|"]
    for s in summary:
        lines.append(f"| {s['family']} | {s['method']} | {s['scenes']} | {100 * s['successes'] / s['trials']:.0f}% "
                     f"({s['successes']}/{s['trials']}) | {s['time_median_s']:.2f} | {s['failures']} |")
    return "\n".join(lines)


def stderr_progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)
