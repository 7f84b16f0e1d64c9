"""``smmp task-bench``: the rearrangement benchmark (m objects on m+1 tables), both domains.

Writes one CSV row per (domain, m, instance) as soon as that instance finishes, so an
interrupted run keeps its rows and a re-run with the same output directory resumes
(rows already present for the same planner, instance and seed are skipped). Plots the median
search time and the median number of generated nodes against m for both domains.
"""

from __future__ import annotations

import collections
import csv
import statistics
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path

from smmp.errors import SmmpError
from smmp.plots import save_figure
from smmp.rearrangement import DOMAINS, MAX_OBJECTS, MIN_OBJECTS, domain_file, generate, write_instance
from smmp.taskplan import create_task_planner

COLUMNS = ("planner", "domain", "m", "instance", "seed", "solved", "status", "valid", "plan_length",
           "search_time", "total_time", "expanded", "generated", "solved_by")
CSV_NAME = "task_bench.csv"
PLOT_NAME = "task_bench"
TABLE_SIZES = (2, 4, 8, 12, 16)


def register(sub) -> None:
    p = sub.add_parser(
        "task-bench", help="rearrangement benchmark: AKR vs separated base-arm domain",
        description="Generate m-object rearrangement problems in both domains, solve them, write "
                    "per-instance CSV rows (resumable) and plot median time and generated nodes against m.")
    p.add_argument("--sizes", default="2-16", help="object counts m: '2-16', '2,4,8' or a mix (default 2-16)")
    p.add_argument("--instances", type=int, default=50, help="instances per size (default 50)")
    p.add_argument("--planner", default="fast-downward", help="task planner name (default fast-downward)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help="planner parameter (repeatable)")
    p.add_argument("--timeout", type=float, default=60.0, help="time limit per instance in seconds (default 60)")
    p.add_argument("--out", default="results/task-bench", help="output directory (default results/task-bench)")
    p.add_argument("--jobs", type=int, default=2, help="instances solved in parallel (default 2)")
    p.add_argument("--seed", type=int, default=0, help="benchmark seed (default 0)")
    p.add_argument("--domains", default="akr,separated", help="comma list of: akr, separated")
    p.add_argument("--no-plot", action="store_true", help="write the CSV only")
    p.set_defaults(func=run)


def parse_sizes(text: str) -> list[int]:
    sizes: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                lo, hi = (int(s) for s in part.split("-", 1))
                if lo > hi:
                    raise ValueError
                sizes.update(range(lo, hi + 1))
            elif part:
                sizes.add(int(part))
        except ValueError:
            raise SmmpError(f"--sizes {text!r}: expected sizes like 2-16 or 2,4,8") from None
    if not sizes or min(sizes) < MIN_OBJECTS or max(sizes) > MAX_OBJECTS:
        raise SmmpError(f"--sizes {text!r}: sizes must lie in {MIN_OBJECTS}..{MAX_OBJECTS}")
    return sorted(sizes)


def _key(row) -> tuple:
    return (row["planner"], row["domain"], int(row["m"]), int(row["instance"]), int(row["seed"]))


def read_rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames is None:
            return []
        if tuple(reader.fieldnames) != COLUMNS:
            raise SmmpError(f"{path}: header {','.join(reader.fieldnames)} is not a task-bench CSV "
                            f"({','.join(COLUMNS)}); choose another --out")
        return list(reader)


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def run_benchmark(sizes, instances: int, planner_name: str, params: dict, out: Path, jobs: int,
                  seed: int = 0, timeout: float = 60.0, domains=tuple(DOMAINS), log=None) -> Path:
    """Run (or resume) the benchmark; returns the CSV path."""
    log = log or sys.stderr
    if instances < 1:
        raise SmmpError(f"--instances: must be at least 1, got {instances}")
    if jobs < 1:
        raise SmmpError(f"--jobs: must be at least 1, got {jobs}")
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / CSV_NAME
    done = {_key(r) for r in read_rows(csv_path)}
    planner = create_task_planner(planner_name, params, where=f"--planner {planner_name}")
    todo = []
    for m in sizes:
        for i in range(instances):
            inst = generate(m, i, seed)
            missing = [d for d in domains if (planner_name, d, m, i, inst.seed) not in done]
            if missing:
                paths = write_instance(inst, out / "problems")
                todo += [(d, inst, paths[d]) for d in missing]
    total = len(todo)
    skipped = len(sizes) * instances * len(domains) - total
    print(f"task-bench: {total} runs to do ({skipped} already in {csv_path}), planner {planner_name}, "
          f"{jobs} jobs", file=log, flush=True)
    new_file = not csv_path.exists() or csv_path.stat().st_size == 0
    lock = threading.Lock()
    start = time.perf_counter()

    def one(item):
        d, inst, problem = item
        return item, planner.solve(domain_file(d), problem, timeout=timeout)

    with csv_path.open("a", newline="") as f, ThreadPoolExecutor(jobs) as pool:
        writer = csv.writer(f)
        if new_file:
            writer.writerow(COLUMNS)
            f.flush()
        pending = set()
        queue = iter(todo)
        finished = 0
        try:
            for item in queue:  # keep at most 2*jobs submitted, so an interrupt stops quickly
                pending.add(pool.submit(one, item))
                if len(pending) >= 2 * jobs:
                    finished += _drain(pending, writer, f, lock, planner_name, total, finished, start, log)
            while pending:
                finished += _drain(pending, writer, f, lock, planner_name, total, finished, start, log)
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
    return csv_path


def _drain(pending, writer, f, lock, planner_name, total, finished, start, log) -> int:
    ready, _ = wait(pending, return_when=FIRST_COMPLETED)
    n = 0
    for fut in ready:
        pending.discard(fut)
        (d, inst, _), res = fut.result()
        row = (planner_name, d, inst.m, inst.index, inst.seed, int(res.solved), res.status,
               "" if res.valid is None else int(res.valid), res.plan_length if res.solved else "",
               res.search_time, round(res.total_time, 4), res.expanded, res.generated, res.solved_by)
        with lock:
            writer.writerow([_fmt(v) for v in row])
            f.flush()
        n += 1
        done = finished + n
        elapsed = time.perf_counter() - start
        eta = elapsed / done * (total - done)
        print(f"[{done:>{len(str(total))}}/{total}] m={inst.m:<2} #{inst.index:<3} {d:<9} {res.status:<10} "
              f"len={res.plan_length:<3} generated={res.generated}  {res.total_time:.2f}s  "
              f"(elapsed {elapsed:.0f}s, eta {eta:.0f}s)", file=log, flush=True)
    return n


def _num(v):
    return None if v in ("", None) else float(v)


def summarize(rows: list[dict], planner_name: str | None = None) -> dict:
    """{(domain, m): {"n", "solved", "timeouts", "solved_by", "time", "total_time", "generated", "expanded",
    "length"}}: counts, and medians over the solved instances. ``solved_by`` counts the search stage that
    found each plan (empty for single-stage planners)."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        if planner_name is None or r["planner"] == planner_name:
            groups.setdefault((r["domain"], int(r["m"])), []).append(r)
    out = {}
    for key, rs in groups.items():
        ok = [r for r in rs if r["solved"] == "1"]

        def med(col):
            vals = [_num(r[col]) for r in ok if _num(r[col]) is not None]
            return statistics.median(vals) if vals else None
        by = collections.Counter(r["solved_by"] for r in ok if r.get("solved_by"))
        out[key] = {"n": len(rs), "solved": len(ok), "time": med("search_time"), "total_time": med("total_time"),
                    "generated": med("generated"), "expanded": med("expanded"), "length": med("plan_length"),
                    "timeouts": sum(r["status"] == "timeout" for r in rs), "solved_by": dict(by)}
    return out


def _ratios(rows: list[dict], m: int, planner_name: str | None) -> list[float]:
    lengths: dict[tuple, dict] = {}
    for r in rows:
        if int(r["m"]) == m and r["solved"] == "1" and (planner_name is None or r["planner"] == planner_name):
            lengths.setdefault((r["instance"], r["seed"]), {})[r["domain"]] = float(r["plan_length"])
    return [1 - v["akr"] / v["separated"] for v in lengths.values() if "akr" in v and v.get("separated")]


def depth_reduction(rows: list[dict], m: int, planner_name: str | None = None) -> float | None:
    """Mean over instances of 1 - len(AKR plan) / len(separated plan) at size m (paired by instance;
    instances not solved in both domains are left out, see :func:`table`)."""
    ratios = _ratios(rows, m, planner_name)
    return statistics.mean(ratios) if ratios else None


def table(rows: list[dict], planner_name: str | None = None, sizes=TABLE_SIZES) -> str:
    s = summarize(rows, planner_name)
    present = sorted({m for (_, m) in s})
    show = sorted({m for m in sizes if m in present} | ({max(present)} if present else set()))
    head = ("| m | domain | solved | timeouts | median search time (s) | median total time (s) | median generated "
            "| median expanded | median plan length | solved by |")
    lines = [head, "|" + "---|" * 10]

    def f(v, spec):
        return "n/a" if v is None else format(v, spec)
    for m in show:
        for d in DOMAINS:
            if (d, m) in s:
                e = s[(d, m)]
                by = ", ".join(f"{k} {v}" for k, v in sorted(e["solved_by"].items())) or "-"
                lines.append(f"| {m} | {d} | {e['solved']}/{e['n']} | {e['timeouts']} | {f(e['time'], '.4f')} | "
                             f"{f(e['total_time'], '.2f')} | {f(e['generated'], '.0f')} | "
                             f"{f(e['expanded'], '.0f')} | {f(e['length'], '.0f')} | {by} |")
    if present:
        top = max(present)
        red = depth_reduction(rows, top, planner_name)
        a, b = s.get(("akr", top)), s.get(("separated", top))
        lines.append("")
        if red is not None:
            pairs = len(_ratios(rows, top, planner_name))
            lines.append(f"plan length (search depth) reduction at m={top}: {100 * red:.1f}% "
                         f"(mean over the {pairs} instances solved in both domains of 1 - AKR/separated)")
        if a and b and a["generated"] and b["generated"]:
            lines.append(f"median generated nodes at m={top}: AKR {a['generated']:.0f} vs separated "
                         f"{b['generated']:.0f} (AKR = {a['generated'] / b['generated']:.3f} x separated)")
    return "\n".join(lines)


def plot(rows: list[dict], out_stem: Path, planner_name: str | None = None) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = summarize(rows, planner_name)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    labels = {"akr": "AKR domain", "separated": "separated base-arm domain"}
    for d, style in (("akr", "o-"), ("separated", "s--")):
        ms = sorted(m for (dd, m) in s if dd == d)
        if not ms:
            continue
        for ax, col in zip(axes, ("time", "generated")):
            pts = [(m, s[(d, m)][col]) for m in ms if s[(d, m)][col] is not None]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=labels[d], markersize=4)
    axes[0].set_ylabel("median search time (s)")
    axes[1].set_ylabel("median generated nodes")
    for ax in axes:
        ax.set_xlabel("number of objects m")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Rearrangement of m objects on m+1 tables ({planner_name or 'all planners'})", fontsize=10)
    return save_figure(fig, out_stem, dpi=150)


def run(args) -> int:
    from smmp.commands.task import parse_params

    sizes = parse_sizes(args.sizes)
    domains = tuple(d.strip() for d in args.domains.split(",") if d.strip())
    for d in domains:
        if d not in DOMAINS:
            raise SmmpError(f"--domains: {d!r} is not one of: {', '.join(DOMAINS)}")
    if args.timeout <= 0:
        raise SmmpError(f"--timeout: must be positive, got {args.timeout:g}")
    params = parse_params(args.planner, args.param)
    out = Path(args.out)
    start = time.perf_counter()
    csv_path = run_benchmark(sizes, args.instances, args.planner, params, out, args.jobs,
                             seed=args.seed, timeout=args.timeout, domains=domains)
    wanted = {(args.planner, d, m, i, generate(m, i, args.seed).seed)
              for m in sizes for i in range(args.instances) for d in domains}
    rows = [r for r in read_rows(csv_path) if _key(r) in wanted]
    text = table(rows, args.planner)
    (out / "summary.md").write_text(text + "\n")
    print(text)
    if not args.no_plot:
        paths = plot(rows, out / PLOT_NAME, args.planner)
        print("plots: " + ", ".join(map(str, paths)))
    print(f"csv: {csv_path}  ({time.perf_counter() - start:.0f} s)")
    return 0
