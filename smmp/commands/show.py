"""``smmp show RESULT``: replay a plan result from above (figure + HTML animation)."""

from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("show", help="replay a plan result from above: PNG/PDF figure and an HTML animation",
                       description="Draw a result file of `smmp plan --out` from above (floor plane) and write a "
                                   "self-contained HTML page that replays it in the browser.")
    p.add_argument("result", help="result JSON written by `smmp plan --out`")
    p.add_argument("--problem", default=None,
                   help="problem folder or name (default: the folder the result records, else its name on the "
                        "problem search path); its content must match the result's")
    p.add_argument("--out", default=None, help="output path without extension (default: next to the result)")
    p.set_defaults(func=run)


def run(args) -> int:
    from smmp.locate import result_problem
    from smmp.problem import load_problem
    from smmp.show import figure, html, load_result

    result = load_result(args.result)
    problem = load_problem(result_problem(result, args.result, args.problem))
    base = Path(args.out) if args.out else Path(args.result).with_suffix("")
    base.parent.mkdir(parents=True, exist_ok=True)
    paths = figure(problem, result, base) + [html(problem, result, base.with_suffix(".html"))]
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0
