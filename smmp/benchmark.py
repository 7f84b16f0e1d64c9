"""Benchmark runs: problems x stacks x seeded trials, kept on disk trial by trial.

Every finished trial is appended to ``trials.jsonl`` (one JSON object per line) and its
full result (with trajectories) written under ``results/``; a re-run with the same output
folder skips the trials already there, so an interrupted run loses nothing. Trials with
the same seed start from the same sampled base pose whatever the stack, so methods are
compared on identical starts.
"""

from __future__ import annotations

import json
import os
import re
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable

from smmp.errors import SmmpError
from smmp.outputs import write_atomic

if TYPE_CHECKING:
    from smmp.actions import PlanningSettings

TRIALS_FILE = "trials.jsonl"
TORN_SUFFIX = ".torn"  # lines of trials.jsonl that were cut short, moved aside
SUMMARY_FIELDS = ["problem", "method", "trials", "successes", "success_rate", "time_median_s", "time_p90_s",
                  "base_effort_median_m", "arm_effort_median_rad", "failures"]


@dataclass(frozen=True)
class Trial:
    problem: str  # folder path
    stack_name: str
    seed: int
    name: str = ""  # the problem's name (scene.toml ``name``); default: the folder's name

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.name or Path(self.problem).name, self.stack_name, self.seed)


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
    """The trial rows of ``trials.jsonl``, one per (problem, method, seed) (the last written
    wins); torn lines are skipped (:func:`repair_trials` moves them aside)."""
    path = out_dir / TRIALS_FILE
    rows: dict[tuple[str, str, int], dict] = {}
    if path.exists():
        for line in _parse_lines(path.read_bytes())[0]:
            row = json.loads(line)
            rows[row_key(row)] = row
    return list(rows.values())


def finished_keys(out_dir: Path) -> set[tuple[str, str, int]]:
    return {row_key(r) for r in load_rows(out_dir)}


def summary_row(result: dict) -> dict:
    """The per-trial line of ``trials.jsonl``: everything but the trajectories."""
    row = {k: v for k, v in result.items() if k != "steps"}
    row["steps"] = [{k: v for k, v in s.items() if k != "trajectory"} for s in result["steps"]]
    row["step_success"] = [s["success"] for s in result["steps"]]
    return row


def failed_trial(trial: Trial, reason: str, kind: str = "error") -> dict:
    """The result of a trial that ended before a plan result existed (bad input, crash)."""
    return {"problem": trial.key[0], "method": trial.stack_name, "seed": trial.seed, "start": None,
            "success": False, "failure": kind, "failure_kind": kind, "failure_reason": reason,
            "planning_time_s": 0.0, "base_effort_m": 0.0, "arm_effort_rad": 0.0, "actions": [], "steps": []}


def run_trial(trial: Trial, stack_spec: dict, settings: PlanningSettings) -> dict:
    """Run one trial (in this or a worker process) through :class:`smmp.Planner`; returns
    the full result dict."""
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


def _store(out_dir: Path, result: dict) -> dict:
    row = summary_row(result)
    detail = out_dir / "results" / row["problem"] / row["method"] / f"seed-{row['seed']}.json"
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
                  progress: Callable[[str], None] | None = None) -> list[dict]:
    """Run the trials not yet in ``out_dir`` with ``settings`` (default: the defaults);
    returns the rows of the newly finished ones."""
    if settings is None:
        from smmp.actions import PlanningSettings

        settings = PlanningSettings()
    out_dir.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda m: None)
    repaired = repair_trials(out_dir)
    if repaired:
        say(repaired)
    done = finished_keys(out_dir)
    todo = [t for t in trials if t.key not in done]
    total = len(todo)
    rows: list[dict] = []
    if len(done):
        say(f"resuming: {len(done)} trials already in {out_dir / TRIALS_FILE}, {total} to run")
    t0 = time.perf_counter()

    def report(row):
        rows.append(row)
        n = len(rows)
        eta = (time.perf_counter() - t0) / n * (total - n)
        mark = "ok" if row["success"] else f"FAIL ({row['failure_reason'][:70]})"
        say(f"[{n}/{total}] {row['problem']} {row['method']} seed {row['seed']}: "
            f"{row['planning_time_s']:.2f} s {mark}  (eta {eta:.0f} s)")

    if jobs <= 1:
        for t in todo:
            report(_store(out_dir, run_trial(t, stacks[t.stack_name], settings)))
        return rows
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_trial, t, stacks[t.stack_name], settings): t for t in todo}
        for fut in as_completed(futures):
            t = futures[fut]
            try:
                result = fut.result()
            except Exception as exc:  # a crashed worker: recorded as a failed trial
                result = failed_trial(t, f"crash: {type(exc).__name__}: {exc}", kind="crash")
            report(_store(out_dir, result))
    return rows


def _median(xs):
    return statistics.median(xs) if xs else float("nan")


def _p90(xs):
    if not xs:
        return float("nan")
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.9 * (len(xs) - 1))))]


def _failure_kinds(rows: list[dict]) -> dict[str, int]:
    """How many of ``rows`` failed with each ``failure_kind`` (in order of first appearance)."""
    kinds: dict[str, int] = {}
    for r in rows:
        if not r["success"]:
            key = r.get("failure_kind") or "unknown"
            kinds[key] = kinds.get(key, 0) + 1
    return kinds


def summarise(rows: list[dict]) -> list[dict]:
    """One row per (problem, method): success rate and medians (efforts over successes)."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["problem"], r["method"]), []).append(r)
    out = []
    for (problem, method), rs in groups.items():
        ok = [r for r in rs if r["success"]]
        times = [r["planning_time_s"] for r in rs]
        reasons = _failure_kinds(rs)
        out.append({
            "problem": problem, "method": method, "trials": len(rs), "successes": len(ok),
            "success_rate": len(ok) / len(rs),
            "time_median_s": _median(times), "time_p90_s": _p90(times),
            "base_effort_median_m": _median([r["base_effort_m"] for r in ok]),
            "arm_effort_median_rad": _median([r["arm_effort_rad"] for r in ok]),
            "failures": ", ".join(f"{k} x{v}" for k, v in sorted(reasons.items(), key=lambda kv: -kv[1])),
        })
    return sorted(out, key=lambda r: (r["problem"], r["method"]))


def format_table(summary: list[dict]) -> str:
    head = ("| problem | method | trials | success | time median (s) | time p90 (s) | base effort (m) "
            "| arm effort (rad) | failures |\n|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for s in summary:
        lines.append(f"| {s['problem']} | {s['method']} | {s['trials']} | {100 * s['success_rate']:.0f}% "
                     f"| {s['time_median_s']:.2f} | {s['time_p90_s']:.2f} | {s['base_effort_median_m']:.2f} "
                     f"| {s['arm_effort_median_rad']:.2f} | {s['failures']} |")
    return "\n".join(lines)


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
