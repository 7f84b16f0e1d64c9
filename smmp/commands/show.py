"""``smmp show RESULT``: replay a plan result (top-down figure, 3D HTML replay, optional plots)."""

from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("show", help="replay a plan result: top-down PNG/PDF figure and a self-contained 3D HTML replay",
                       description="Draw a result file of `smmp plan --out` from above (floor plane) and write a "
                                   "self-contained HTML page that replays it in 3D in the browser, offline "
                                   "(see docs/visualisation.md).")
    p.add_argument("result", help="result JSON written by `smmp plan --out`")
    p.add_argument("--problem", default=None,
                   help="problem folder or name (default: the folder the result records, else its name on the "
                        "problem search path); its content must match the result's")
    p.add_argument("--out", default=None, help="output path without extension (default: next to the result)")
    p.add_argument("--plots", action="store_true",
                   help="also BASE_joints.{png,pdf} (joint trajectories over time) and BASE_clearance.{png,pdf}")
    p.set_defaults(func=run)


def run(args) -> int:
    from smmp.locate import result_problem
    from smmp.outputs import check_output_file
    from smmp.problem import load_problem
    from smmp.show import figure, load_result
    from smmp.viewer3d import write_html

    base = Path(args.out) if args.out else Path(args.result).with_suffix("")
    check_output_file(base.with_suffix(".html"), "--out" if args.out else "output (next to the result)")
    result = load_result(args.result)
    problem = load_problem(result_problem(result, args.result, args.problem))
    base.parent.mkdir(parents=True, exist_ok=True)
    paths = figure(problem, result, base, where=args.result) + [write_html(problem, result, base.with_suffix(".html"), where=args.result)]
    if args.plots:
        from smmp.showplots import plots

        paths += plots(problem, result, base, where=args.result)
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0
