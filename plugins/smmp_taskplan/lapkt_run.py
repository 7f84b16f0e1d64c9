"""``python -m smmp_taskplan.lapkt_run CLASS OPTIONS_JSON``: one LAPKT search in a fresh process.

Started by :mod:`.lapkt_search` inside a call's private working directory, which holds the
problem as ``domain.pddl`` + ``problem.pddl``. It uses LAPKT's Python API only: LAPKT's
Tarski front end grounds the problem into the planner object named ``CLASS`` (in
``lapkt.planner``), then ``setup()`` and ``solve()``. LAPKT writes its plan, its log and its
prints into the working directory.

Why a fresh process and not the warm planner worker: with SciPy's optimisation modules loaded
(Unified Planning imports them), LAPKT 0.2.1's C++ output stops after the first number and
its searches end without a plan. Here nothing but LAPKT and Tarski is imported.

Exit status: 0 the search ran (whether or not it found a plan; see the log), 3 the grounder
failed (its message is in ``lapkt.error``).
"""

from __future__ import annotations

import ctypes
import json
import sys

ERROR_FILE = "lapkt.error"
#: Exit status when the grounder proves the goal unreachable (a verdict, not a failure).
UNREACHABLE_EXIT = 5


def main(argv: list[str]) -> int:
    planner_class, options = argv[0], json.loads(argv[1])
    from lapkt import planner
    from lapkt.pddl.tarski import ground_generate_task
    from tarski.grounding.errors import ReachabilityLPUnsolvable

    engine = getattr(planner, planner_class)()
    for attr, value in options.items():
        setattr(engine, attr, value)
    try:
        ground_generate_task("domain.pddl", "problem.pddl", engine)
    except ReachabilityLPUnsolvable:
        return UNREACHABLE_EXIT
    except Exception as exc:  # noqa: BLE001 - Tarski and clingo raise many kinds
        with open(ERROR_FILE, "w") as f:
            f.write(f"{type(exc).__name__}: {' '.join(str(exc).split())[:300]}")
        return 3
    sys.stdout.flush()
    engine.setup(True)
    engine.solve()
    del engine  # closes LAPKT's log file
    ctypes.CDLL(None).fflush(None)  # LAPKT's C++ prints go through C stdio
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
