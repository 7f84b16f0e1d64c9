"""``smmp compare``: the paper's comparison, and yours beside it.

Runs every selected stack on every selected problem over seeded random starts, keeps each
finished trial on disk (resumable), prints the table and writes CSV, Markdown and plots.
"""

from __future__ import annotations

import csv
import io
import os
import sys
from pathlib import Path

from smmp.errors import SmmpError

DEFAULT_PROBLEMS = ("door_corridor", "kitchen_drawer")
DEFAULT_TRIALS = 5
# Seconds per action unless --time-budget says otherwise: the default comparison is a quick
# look (every method, door and drawer, in about 2 minutes on 2 cores) in which a sampling
# planner that cannot find a path stops early; the table's header says so, and the run ends
# with the paper-scale command (paper_scale_command).
DEFAULT_BUDGET_S = 10.0
PAPER_BUDGET_S = 300.0  # s per action (paper, "Comparisons with Baselines")
DEFAULT_JOBS = os.cpu_count() or 1  # trials are single-threaded: one per core


def register(sub) -> None:
    p = sub.add_parser("compare", help="benchmark methods/stacks on problems over seeded starts (table + plots)",
                       description="Run methods and stack files on problem folders over seeded random starts; "
                                   "every finished trial is kept in OUT/trials.jsonl and a re-run resumes. "
                                   "Prints a table and writes OUT/summary.csv, OUT/summary.md and plots.")
    p.add_argument("--preset", default=None, metavar="NAME",
                   help="a named comparison from a plugin (stacks, problems, settings, trials; `smmp plugins` "
                        "lists them), e.g. ablation; --problems, --trials and --methods still override")
    p.add_argument("--problems", default=None,
                   help="comma-separated problem folders or names (current folder, $SMMP_PROBLEMS, shipped) and "
                        "generated:FAMILY:N (N scenes of a scene family, seeds 0..N-1, written to OUT/problems/ "
                        f"and planned once each; default: {','.join(DEFAULT_PROBLEMS)}, or the preset's)")
    p.add_argument("--methods", default=None,
                   help="comma-separated method names (default: every registered method; 'none': only the --stack files)")
    p.add_argument("--stack", action="append", default=[], metavar="FILE",
                   help="add a stack file as a method (repeatable); named after the file")
    p.add_argument("--vary", action="append", default=[], metavar="KIND=A,B",
                   help="one variant per component name for KIND, e.g. initialiser=stationary,interpolated,astar")
    p.add_argument("--trials", type=int, default=None,
                   help=f"seeded starts per problem (default {DEFAULT_TRIALS}, or the preset's)")
    p.add_argument("--seed", type=int, default=0, help="first seed (trial i uses seed + i)")
    p.add_argument("--time-budget", type=float, default=DEFAULT_BUDGET_S,
                   help="seconds per action, every method (default %(default)g; the paper gave RRT-Connect 300)")
    p.add_argument("--jobs", type=int, default=DEFAULT_JOBS,
                   help="trials at a time: worker processes, or the CPUs of a local Ray instance (default: the "
                        "machine's cores, %(default)s)")
    p.add_argument("--executor", default="local",
                   help="where trials run: local (worker processes) or ray (Ray tasks; pip install -e \".[ray]\"); "
                        "default %(default)s")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="with --executor ray: the Ray cluster to run on (e.g. auto, or ray://HEAD:10001); "
                        "default: a local Ray instance of --jobs CPUs")
    p.add_argument("--retry-crashed", action="store_true",
                   help="run again the trials that crashed (their process died) in an earlier run")
    p.add_argument("--out", default="results/compare", help="output folder (default %(default)s)")
    p.add_argument("--ompl-db", default=None, metavar="FILE",
                   help="also write the table's trials as an SQLite database in the layout of OMPL's benchmark "
                        "tools (opens in Planner Arena)")
    p.set_defaults(func=run)


def resolve_problem(name: str) -> str:
    from smmp.locate import find_problem

    return str(find_problem(name, what="--problems").resolve())


GENERATED = "generated:"


def generated_problems(spec: str, out: Path, registry) -> tuple[str, list[str]]:
    """``generated:FAMILY:N``: the family's scenes of seeds 0..N-1 as folders
    ``OUT/problems/FAMILY-seed-K`` (a folder already there is reused, so a resumed run plans
    the same scenes). Returns the family name and the folders."""
    from smmp.commands.generate import folder_name
    from smmp.families import generate

    parts = spec.split(":")
    if len(parts) != 3 or not parts[2].isdigit() or int(parts[2]) < 1:
        raise SmmpError(f"--problems {spec!r}: expected generated:FAMILY:N with N a positive number of scenes")
    family = registry.family(parts[1], f"--problems {spec}")
    folders = []
    for seed in range(int(parts[2])):
        folder = out / "problems" / folder_name(family.name, seed)
        if not (folder / "scene.toml").is_file():
            generate(family, seed, folder)
        folders.append(str(folder.resolve()))
    return family.name, folders


def stack_specs(args, registry, preset=None) -> dict[str, dict]:
    from smmp.components import KINDS
    from smmp.stack import read_stack_toml, stack_from_dict

    specs: dict[str, dict] = {}
    if (args.methods is not None and args.methods.strip() == "none") or (preset and args.methods is None):
        methods = []  # only the --stack files (and the preset's stacks)
    else:
        methods = args.methods.split(",") if args.methods else sorted(registry.methods)
    base = []
    for m in filter(None, (m.strip() for m in methods)):
        registry.method(m, "--methods")
        base.append((m, {"method": m}, f"method {m}"))
    for f in args.stack:
        path = Path(f)
        if path.stem in registry.methods:
            raise SmmpError(f"--stack {f}: its name {path.stem!r} is a registered method's; rename the file "
                            f"(e.g. {path.stem}-mine.toml) so the table can tell them apart")
        base.append((path.stem, read_stack_toml(path), str(path)))
    for name, data in (preset.stacks.items() if preset else ()):
        base.append((name, dict(data), f"preset {preset.name}: {name}"))
    if not base:
        raise SmmpError("no methods to compare: install a plugin providing methods, or pass --stack FILE")
    for name, data, where in base:
        variants = [(name, data)]
        for v in args.vary:
            kind, _, names = v.partition("=")
            if kind not in KINDS or not names:
                raise SmmpError(f"--vary {v!r}: expected KIND=NAME[,NAME...] with KIND one of {', '.join(KINDS)}")
            variants = [(f"{n}[{kind}={c}]", {**d, kind: {"name": c}}) for n, d in variants
                        for c in names.split(",")]
        for vname, vdata in variants:
            # reject bad names and values before running anything
            stack = stack_from_dict(vdata, registry, where)
            for line in stack.warnings:
                print(f"{line} (stack {vname})", file=sys.stderr)
            specs[vname] = {"data": vdata, "where": where, "stack": stack}
    return specs


def csv_text(fields: list[str], rows: list[dict]) -> str:
    text = io.StringIO(newline="")
    w = csv.DictWriter(text, fieldnames=fields, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
    return text.getvalue()


CUMULATIVE_FIELDS = ["problem", "method", "step", "action", "trials", "cumulative_success_pct"]


def cumulative_lines(rows: list[dict]) -> list[dict]:
    """One line per problem, method and step: the share of trials whose steps 1..k all
    succeeded (the paper's ablation figure, as numbers)."""
    from smmp.metrics import cumulative_rates

    lines = []
    for (problem, method), rates in cumulative_rates(rows).items():
        rs = [r for r in rows if r["problem"] == problem and r["method"] == method]
        actions = max((r.get("actions") or [] for r in rs), key=len)
        lines += [{"problem": problem, "method": method, "step": k + 1, "action": actions[k], "trials": len(rs),
                   "cumulative_success_pct": round(rate, 2)} for k, rate in enumerate(rates)]
    return lines


def by_family(rows: list[dict], family_of: dict[str, str]) -> list[dict]:
    """The rows as the figures draw them: the scenes of a generated family pooled under one
    problem, ``FAMILY family`` (the families table has them family by family too). One
    panel per scene made 160 generated scenes a 7 MB figure that took minutes to draw."""
    return [{**r, "problem": f"{family_of[r['problem']]} family"} if r["problem"] in family_of else r for r in rows]


def run(args) -> int:
    from smmp.benchmark import (SUMMARY_FIELDS, TRIAL_FIELDS, Trial, config_hash, format_table, load_rows, row_key,
                                run_benchmark, stderr_progress, summarise, trial_config, trial_line)
    from smmp.locate import scene_hash
    from smmp.outputs import write_atomic
    from smmp.plots import comparison_figure, cumulative_success_figure
    from dataclasses import replace

    from smmp.registry import default_registry

    registry = default_registry()
    preset = registry.preset(args.preset, "--preset") if args.preset else None
    at_scale = paper_scale_command(args, preset)  # from the selection as given, before defaults
    if args.trials is None:
        args.trials = preset.trials if preset else DEFAULT_TRIALS
    if args.problems is None:
        args.problems = ",".join(preset.problems if preset else DEFAULT_PROBLEMS)
    if args.trials < 1:
        raise SmmpError(f"--trials: must be at least 1, got {args.trials}")
    if args.jobs < 1:
        raise SmmpError(f"--jobs: must be at least 1, got {args.jobs}")
    from smmp.commands.plan import check_seed, planning_settings
    from smmp.outputs import check_output_dir, check_output_file

    check_seed(args.seed)
    if args.ompl_db is not None:
        check_output_file(args.ompl_db, "--ompl-db")
    from smmp.executors import make_executor

    executor = make_executor(args.executor, args.jobs, args.address)  # no ray installed: one line
    settings = planning_settings(args.time_budget)  # a positive, finite budget, checked before any trial
    if preset:
        settings = replace(settings, **preset.settings)
    check_output_dir(args.out)
    specs = stack_specs(args, registry, preset)
    out = Path(args.out)
    problems, family_of = [], {}  # family_of: generated problem name -> its family
    for ref in filter(None, (p.strip() for p in args.problems.split(","))):
        if ref.startswith(GENERATED):
            family, folders = generated_problems(ref, out, registry)
            family_of.update({Path(f).name: family for f in folders})
            problems += folders
        else:
            problems.append(resolve_problem(ref))
    from smmp.problem import load_problem

    names = {p: load_problem(p).name for p in problems}  # fail fast on a bad folder
    if len(set(names.values())) < len(names):
        twice = sorted({n for n in names.values() if list(names.values()).count(n) > 1})
        raise SmmpError(f"--problems: several folders hold a problem named {twice[0]!r}; "
                        "trials are kept by problem name, so give each one once")
    hashes = {p: scene_hash(p) for p in problems}
    # seed by seed, every method in turn: a machine whose speed drifts while the benchmark
    # runs (measured here: up to 2x within an hour) then slows every method alike, where
    # running one method's trials after another's put the drift into their ratio
    trials = [Trial(p, name, seed, names[p], trial_config(hashes[p], specs[name]["stack"], settings, seed, registry))
              for p in problems
              for seed in range(args.seed, args.seed + (1 if Path(p).name in family_of else args.trials))
              for name in specs]
    run_benchmark(trials, specs, out, jobs=args.jobs, settings=settings, progress=stderr_progress,
                  executor=executor, retry_crashed=args.retry_crashed)
    wanted = {(t.key, t.config_hash) for t in trials}
    keys = {k for k, _ in wanted}
    stored = [r for r in load_rows(out) if row_key(r) in keys]
    rows = [r for r in stored if (row_key(r), config_hash(r)) in wanted]
    if len(stored) > len(rows):
        stderr_progress(f"{len(stored) - len(rows)} row(s) of these trials under other configurations stay in "
                        f"{out / 'trials.jsonl'}; they are not in this table")
    summary = summarise(rows)
    header = (f"{args.trials} seeded start(s) per problem{' (generated scenes: one)' if family_of else ''}, "
              f"{settings.time_budget:g} s per action for every method")
    table = format_table(summary)
    print(header)
    print(table)
    write_atomic(out / "summary.md", header + "\n\n" + table + "\n")
    write_atomic(out / "summary.csv", csv_text(SUMMARY_FIELDS, summary))
    order = {t.key: i for i, t in enumerate(trials)}
    rows.sort(key=lambda r: order[row_key(r)])
    write_atomic(out / "trials.csv", csv_text(TRIAL_FIELDS, [trial_line(r) for r in rows]))
    if args.ompl_db is not None:
        from smmp import __version__
        from smmp.ompldb import write_ompl_db

        write_ompl_db(args.ompl_db, rows, {n: spec["stack"].to_dict() for n, spec in specs.items()},
                      settings.time_budget, f"smmp {__version__}")
    if family_of:
        from smmp.benchmark import format_family_table, summarise_families

        families = format_family_table(summarise_families(rows, family_of))
        print()
        print(families)
        write_atomic(out / "families.md", families + "\n")
    write_atomic(out / "cumulative_success.csv", csv_text(CUMULATIVE_FIELDS, cumulative_lines(rows)))
    plotted = by_family(rows, family_of)
    figs = comparison_figure(plotted, out / "comparison") + cumulative_success_figure(plotted, out / "cumulative_success")
    print(f"results in {out}/ (trials.jsonl, trials.csv, summary.csv, summary.md, cumulative_success.csv, "
          f"{'families.md, ' if family_of else ''}{', '.join(p.name for p in figs)})"
          + (f"; OMPL benchmark database {args.ompl_db}" if args.ompl_db else ""))
    if settings.time_budget < PAPER_BUDGET_S:
        print(f"at the paper's scale ({PAPER_BUDGET_S:g} s per action; hours on 2 cores): {at_scale}")
    return 0


def paper_scale_command(args, preset) -> str:
    """This run's selection (problems, methods, stack files, preset) at the paper's budget,
    with the paper's 50 starts or the preset's own trial count."""
    parts = ["smmp compare"]
    if preset:
        parts.append(f"--preset {preset.name}")
    if args.problems:
        parts.append(f"--problems {args.problems}")
    if args.methods:
        parts.append(f"--methods {args.methods}")
    parts += [f"--stack {f}" for f in args.stack]
    trials = preset.trials if preset else 50
    parts.append(f"--trials {trials} --time-budget {PAPER_BUDGET_S:g} --out results/{preset.name if preset else 'compare'}-paper")
    return " ".join(parts)
