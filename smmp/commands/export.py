"""``smmp export RESULT``: timed joint trajectories of a plan, as CSV or ROS-shaped JSON."""

from __future__ import annotations

import json
import math
import sys


MIN_DT, MAX_DT = 1e-4, 10.0  # s between samples: finer would only make huge files


def register(sub) -> None:
    p = sub.add_parser("export", help="timed joint trajectories of a result (TOPP-RA): CSV or ROS-shaped JSON",
                       description="Time-parameterise every successful action of a result file within the joint "
                                   "velocity and acceleration limits (TOPP-RA) and write, per action, joint names, "
                                   "times, positions, velocities and accelerations. JSON is shaped like ROS "
                                   "trajectory_msgs/JointTrajectory. See docs/visualisation.md.")
    p.add_argument("result", help="result JSON written by `smmp plan --out`")
    p.add_argument("--format", default="json", help="csv or json (default: json)")
    p.add_argument("--out", default=None, help="output file (default: stdout)")
    p.add_argument("--dt", type=float, default=None, help="seconds between samples (default: 0.01)")
    p.add_argument("--problem", default=None,
                   help="problem folder or name (default: the folder the result records, else its name on the "
                        "problem search path); its content must match the result's")
    p.add_argument("--record-durations", action="store_true",
                   help="also write each timed action's duration_s into the result file")
    p.set_defaults(func=run)


def run(args) -> int:
    from smmp.errors import SmmpError
    from smmp.export import FORMATS, timed_steps, to_csv, to_json, with_durations
    from smmp.locate import result_problem
    from smmp.outputs import check_output_file, write_atomic
    from smmp.problem import load_problem
    from smmp.show import load_result
    from smmp.timing import DEFAULT_DT

    if args.format not in FORMATS:
        raise SmmpError(f"--format {args.format!r}: expected one of {', '.join(FORMATS)}")
    dt = DEFAULT_DT if args.dt is None else args.dt
    if not (dt > 0 and math.isfinite(dt)):
        raise SmmpError(f"--dt {args.dt}: expected a positive, finite number of seconds")
    if not MIN_DT <= dt <= MAX_DT:
        raise SmmpError(f"--dt {args.dt}: out of range; allowed: {MIN_DT:g} to {MAX_DT:g} seconds")
    if args.out:
        check_output_file(args.out)
    if args.record_durations:
        check_output_file(args.result, "--record-durations: result file")
    result = load_result(args.result)
    problem = load_problem(result_problem(result, args.result, args.problem))
    steps = timed_steps(problem, result, dt=dt, where=args.result)
    text = to_csv(steps) if args.format == "csv" else to_json(result, steps)
    if args.out:
        write_atomic(args.out, text)
    else:
        sys.stdout.write(text)
    if args.record_durations:
        write_atomic(args.result, json.dumps(with_durations(result, steps), indent=1))
    summary = ", ".join(f"{t.step.action} {t.timed.duration:.2f} s" for t in steps) or "no successful action"
    print(f"timed: {summary}" + (f"; wrote {args.out}" if args.out else ""), file=sys.stderr)
    return 0
