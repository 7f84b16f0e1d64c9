"""Task planner components: UP engines behind ``solve(domain, problem, timeout)``."""

from __future__ import annotations

import time
from pathlib import Path

from smmp.errors import SmmpError
from smmp.taskplan import ERROR, TIMEOUT, TaskPlanResult

from smmp_taskplan.engine import EngineSpec, solve_here
from smmp_taskplan.isolation import HardTimeout, WorkerCrashed, run_isolated

#: Seconds a worker may overrun its time limit (parsing, grounding, validation) before it is killed.
GRACE = 30.0


class UPTaskPlanner:
    """A Unified Planning engine run in an isolated worker process per call."""

    def __init__(self, name: str, spec: EngineSpec, timeout: float):
        if timeout <= 0:
            raise SmmpError(f"task_planner {name}: timeout: must be positive, got {timeout!r}")
        self.name = name
        self.spec = spec
        self.timeout = timeout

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
            return run_isolated(solve_here, (self.spec, str(domain), str(problem), limit), limit + GRACE)
        except HardTimeout:
            return TaskPlanResult(TIMEOUT, engine=self.spec.up_name, total_time=time.perf_counter() - start,
                                  message=f"time limit of {limit:g} s reached (worker killed)")
        except WorkerCrashed as exc:
            last = str(exc).strip().splitlines()[-1:] or ["worker crashed"]
            return TaskPlanResult(ERROR, engine=self.spec.up_name, total_time=time.perf_counter() - start,
                                  message=f"{self.spec.up_name} failed: {last[0]}", log=str(exc))

    def __repr__(self) -> str:
        return f"UPTaskPlanner({self.name!r}, {self.spec!r}, timeout={self.timeout})"


def fast_downward(alias: str = "lama-first", search_config: str = "", timeout: float = 60.0,
                  grounding: str = "auto", validate: bool = True) -> UPTaskPlanner:
    params = ({"fast_downward_search_config": search_config} if search_config
              else {"fast_downward_alias": alias})
    spec = EngineSpec("fast-downward", tuple(params.items()), "fast-downward", grounding, validate)
    return UPTaskPlanner("fast-downward", spec, timeout)


def enhsp(options: str = "", timeout: float = 60.0, grounding: str = "auto",
          validate: bool = True) -> UPTaskPlanner:
    params = {"params": options} if options else {}
    spec = EngineSpec("enhsp", tuple(params.items()), "enhsp", grounding, validate)
    return UPTaskPlanner("enhsp", spec, timeout)
