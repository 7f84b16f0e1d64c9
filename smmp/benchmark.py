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
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Iterable

from smmp.errors import SmmpError

TRIALS_FILE = "trials.jsonl"


@dataclass(frozen=True)
class Trial:
    problem: str  # folder path
    stack_name: str
    seed: int

    @property
    def key(self) -> tuple[str, str, int]:
        return (Path(self.problem).name, self.stack_name, self.seed)


def finished_keys(out_dir: Path) -> set[tuple[str, str, int]]:
    path = out_dir / TRIALS_FILE
    keys = set()
    if path.exists():
        for line in path.read_text().splitlines():
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut short by an interruption: that trial runs again
            keys.add((row["problem"], row["method"], int(row["seed"])))
    return keys


def load_rows(out_dir: Path) -> list[dict]:
    path = out_dir / TRIALS_FILE
    rows = []
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return rows


def summary_row(result: dict) -> dict:
    """The per-trial line of ``trials.jsonl``: everything but the trajectories."""
    row = {k: v for k, v in result.items() if k != "steps"}
    row["steps"] = [{k: v for k, v in s.items() if k != "trajectory"} for s in result["steps"]]
    row["step_success"] = [s["success"] for s in result["steps"]]
    return row


def failed_trial(trial: Trial, reason: str, kind: str = "error") -> dict:
    """The result of a trial that ended before a plan result existed (bad input, crash)."""
    return {"problem": Path(trial.problem).name, "method": trial.stack_name, "seed": trial.seed, "start": None,
            "success": False, "failure": kind, "failure_kind": kind, "failure_reason": reason,
            "planning_time_s": 0.0, "base_effort_m": 0.0, "arm_effort_rad": 0.0, "actions": [], "steps": []}


def run_trial(trial: Trial, stack_spec: dict, time_budget: float | None) -> dict:
    """Run one trial (in this or a worker process) through :class:`smmp.Planner`; returns
    the full result dict."""
    from smmp.actions import PlanningSettings
    from smmp.planner import Planner
    from smmp.registry import default_registry
    from smmp.stack import Stack, stack_from_dict

    registry = default_registry()
    stack = stack_from_dict(stack_spec["data"], registry, stack_spec["where"])
    settings = PlanningSettings() if time_budget is None else replace(PlanningSettings(), time_budget=time_budget)
    try:
        planner = Planner(trial.problem, stack=Stack(trial.stack_name, stack.choices), settings=settings,
                          registry=registry)
        return planner.plan(seed=trial.seed).to_dict()
    except SmmpError as exc:  # e.g. a refiner that needs what the problem lacks: a failed trial, not a crash
        return failed_trial(trial, str(exc))


def _store(out_dir: Path, result: dict) -> dict:
    row = summary_row(result)
    detail = out_dir / "results" / row["problem"] / row["method"] / f"seed-{row['seed']}.json"
    detail.parent.mkdir(parents=True, exist_ok=True)
    detail.write_text(json.dumps(result))
    with open(out_dir / TRIALS_FILE, "a") as fh:
        fh.write(json.dumps(row) + "\n")
        fh.flush()
        os.fsync(fh.fileno())
    return row


def run_benchmark(trials: Iterable[Trial], stacks: dict[str, dict], out_dir: Path, jobs: int = 1,
                  time_budget: float | None = None, progress: Callable[[str], None] | None = None) -> list[dict]:
    """Run the trials not yet in ``out_dir``; returns the rows of the newly finished ones."""
    out_dir.mkdir(parents=True, exist_ok=True)
    done = finished_keys(out_dir)
    todo = [t for t in trials if t.key not in done]
    total = len(todo)
    rows: list[dict] = []
    say = progress or (lambda m: None)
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
            report(_store(out_dir, run_trial(t, stacks[t.stack_name], time_budget)))
        return rows
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_trial, t, stacks[t.stack_name], time_budget): t for t in todo}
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


def summarise(rows: list[dict]) -> list[dict]:
    """One row per (problem, method): success rate and medians (efforts over successes)."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["problem"], r["method"]), []).append(r)
    out = []
    for (problem, method), rs in groups.items():
        ok = [r for r in rs if r["success"]]
        times = [r["planning_time_s"] for r in rs]
        reasons: dict[str, int] = {}
        for r in rs:
            if not r["success"]:
                key = r.get("failure_kind") or "unknown"
                reasons[key] = reasons.get(key, 0) + 1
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
        kinds: dict[str, int] = {}
        for r in rs:
            if not r["success"]:
                kinds[r.get("failure_kind") or "unknown"] = kinds.get(r.get("failure_kind") or "unknown", 0) + 1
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
