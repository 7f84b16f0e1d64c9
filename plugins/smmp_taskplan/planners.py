"""Task planner components behind ``solve(domain, problem, timeout)``: UP engines and LAPKT."""

from __future__ import annotations

import time
from pathlib import Path

from smmp.errors import SmmpError
from smmp.taskplan import ERROR, TIMEOUT, TaskPlanResult

from smmp_taskplan.engine import EngineSpec, solve_here
from smmp_taskplan.isolation import HardTimeout, WorkerCrashed, run_isolated

#: Seconds a worker may overrun its time limit (parsing, grounding, validation) before it is killed.
GRACE = 30.0


class IsolatedTaskPlanner:
    """Runs ``call(spec, domain, problem, limit)`` in an isolated worker process per solve."""

    def __init__(self, name: str, engine: str, call, spec, timeout: float, grace: float):
        if timeout <= 0:
            raise SmmpError(f"task_planner {name}: timeout: must be positive, got {timeout!r}")
        self.name = name
        self.engine = engine
        self.call = call
        self.spec = spec
        self.timeout = timeout
        self.grace = grace

    def solve(self, domain_path, problem_path, timeout: float | None = None) -> TaskPlanResult:
        limit = float(self.timeout if timeout is None else timeout)
        if limit <= 0:
            raise SmmpError(f"timeout: must be positive, got {limit!r}")
        domain, problem = Path(domain_path).resolve(), Path(problem_path).resolve()
        for path, role in ((domain, "domain"), (problem, "problem")):
            if not path.is_file():
                raise SmmpError(f"{path}: {role} file not found")
        start = time.perf_counter()
        try:
            return run_isolated(self.call, (self.spec, str(domain), str(problem), limit), limit + self.grace)
        except HardTimeout:
            return TaskPlanResult(TIMEOUT, engine=self.engine, total_time=time.perf_counter() - start,
                                  message=f"time limit of {limit:g} s reached (worker killed)")
        except WorkerCrashed as exc:
            last = str(exc).strip().splitlines()[-1:] or ["worker crashed"]
            return TaskPlanResult(ERROR, engine=self.engine, total_time=time.perf_counter() - start,
                                  message=f"{self.engine} failed: {last[0]}", log=str(exc))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {self.spec!r}, timeout={self.timeout})"


def _up(name: str, spec: EngineSpec, timeout: float) -> IsolatedTaskPlanner:
    return IsolatedTaskPlanner(name, spec.up_name, solve_here, spec, timeout, GRACE)


def fast_downward(alias: str = "lama-first", search_config: str = "", timeout: float = 60.0,
                  grounding: str = "auto", validate: bool = True) -> IsolatedTaskPlanner:
    params = ({"fast_downward_search_config": search_config} if search_config
              else {"fast_downward_alias": alias})
    spec = EngineSpec("fast-downward", tuple(params.items()), "fast-downward", grounding, validate)
    return _up("fast-downward", spec, timeout)


def enhsp(options: str = "", timeout: float = 60.0, grounding: str = "auto",
          validate: bool = True) -> IsolatedTaskPlanner:
    params = {"params": options} if options else {}
    spec = EngineSpec("enhsp", tuple(params.items()), "enhsp", grounding, validate)
    return _up("enhsp", spec, timeout)


#: Which searches take which LAPKT bound (the others have no such attribute).
_BOUNDS = {"iw_bound": ("siw-bfsf", "siw", "siw+"), "max_novelty": ("siw-bfsf", "bfsf", "bfws")}


def lapkt(search: str = "siw-bfsf", bfws: str = "BFWS-f5", iw_bound: int | None = None,
          max_novelty: int | None = None, timeout: float = 60.0, grounding: str = "auto",
          validate: bool = True) -> IsolatedTaskPlanner:
    from smmp_taskplan.lapkt_search import LapktSpec, solve_with_lapkt

    for attr, value in (("iw_bound", iw_bound), ("max_novelty", max_novelty)):
        if value is None:
            continue
        if search not in _BOUNDS[attr]:
            raise SmmpError(f"task_planner siw-bfsf: {attr}: search {search!r} has no such bound "
                            f"(only {', '.join(_BOUNDS[attr])})")
        if value < 1:
            raise SmmpError(f"task_planner siw-bfsf: {attr}: must be at least 1, got {value}")
    spec = LapktSpec(search, bfws, iw_bound, max_novelty, grounding, validate)
    return IsolatedTaskPlanner("siw-bfsf", spec.engine, solve_with_lapkt, spec, timeout, GRACE)
