"""Task planning as plain data: what a task planner returns and what it must provide.

A task planner component (kind ``task_planner``) is any object with
``solve(domain_path, problem_path, timeout=None) -> TaskPlanResult``. The core only sees
this module's types; which engine runs (Fast Downward, ENHSP, ...) is a plugin's business.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from smmp.errors import SmmpError

SOLVED = "solved"
UNSOLVABLE = "unsolvable"
TIMEOUT = "timeout"
ERROR = "error"
#: Every status a :class:`TaskPlanResult` may carry.
STATUSES = (SOLVED, UNSOLVABLE, TIMEOUT, ERROR)

#: A ground PDDL action as a planner returns it: its name and arguments, e.g.
#: ``("pick-akr", ("robot", "door", "handle", "closed"))``. The motion layer binds it to an
#: :class:`smmp.binding.Action`, the one action type from the task plan to the result.
GroundAction = tuple[str, tuple[str, ...]]


@dataclass(frozen=True)
class SearchStage:
    """One stage of a multi-stage search (e.g. SIW+ then BFS(f)), as the engine reported it."""

    name: str
    solved: bool
    search_time: float | None = None
    expanded: int | None = None
    generated: int | None = None


@dataclass(frozen=True)
class TaskPlanResult:
    """The outcome of one task-planning call.

    ``search_time``, ``expanded`` and ``generated`` are what the engine itself reported
    (``None`` where it reports nothing); ``total_time`` is the wall time of the whole call
    (parsing, grounding, translation, search, validation). ``valid`` is the verdict of a plan
    validator on the returned plan (``None`` when there is no plan or no validation ran).
    ``stages`` holds per-stage statistics of engines that search in stages, in the order they
    ran (empty otherwise); ``search_time``, ``expanded`` and ``generated`` are then their sums.
    """

    status: str
    actions: tuple[GroundAction, ...] = ()
    engine: str = ""
    search_time: float | None = None
    total_time: float = 0.0
    expanded: int | None = None
    generated: int | None = None
    evaluated: int | None = None
    valid: bool | None = None
    message: str = ""
    notes: tuple[str, ...] = ()
    stages: tuple[SearchStage, ...] = ()
    log: str = field(default="", repr=False)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")
        object.__setattr__(self, "actions", tuple((str(n), tuple(map(str, p))) for n, p in self.actions))
        object.__setattr__(self, "notes", tuple(self.notes))
        object.__setattr__(self, "stages", tuple(self.stages))
        if not all(isinstance(st, SearchStage) for st in self.stages):
            raise ValueError("stages must be SearchStage values")

    @property
    def solved(self) -> bool:
        return self.status == SOLVED

    @property
    def plan_length(self) -> int:
        """Number of actions in the plan (0 when there is none)."""
        return len(self.actions)

    @property
    def solved_by(self) -> str:
        """Name of the stage that found the plan ("" when there are no stages or no plan)."""
        return next((st.name for st in self.stages if st.solved), "") if self.solved else ""

    def plan_lines(self) -> list[str]:
        """The plan as ``name(arg, ...)`` lines."""
        return [f"{name}({', '.join(params)})" for name, params in self.actions]

    def to_dict(self, with_log: bool = False) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        out["actions"] = [{"name": n, "params": list(p)} for n, p in self.actions]
        out["notes"] = list(self.notes)
        out["stages"] = [dataclasses.asdict(st) for st in self.stages]
        out["solved_by"] = self.solved_by
        out["plan_length"] = self.plan_length
        if not with_log:
            out.pop("log")
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "TaskPlanResult":
        kw = {f.name: data[f.name] for f in dataclasses.fields(cls) if f.name in data}
        kw["actions"] = tuple((a["name"], tuple(a["params"])) for a in data.get("actions", ()))
        kw["notes"] = tuple(data.get("notes", ()))
        kw["stages"] = tuple(SearchStage(**st) for st in data.get("stages", ()))
        return cls(**kw)


@runtime_checkable
class TaskPlanner(Protocol):
    """What the core expects from a ``task_planner`` component."""

    name: str

    def solve(self, domain_path: str | Path, problem_path: str | Path,
              timeout: float | None = None) -> TaskPlanResult:
        """Plan for the PDDL problem; raise :class:`SmmpError` for malformed input."""
        ...


def create_task_planner(name: str = "fast-downward", params: dict | None = None,
                        where: str = "") -> TaskPlanner:
    """Instantiate the registered task planner ``name`` with validated parameters."""
    from smmp.components import Choice
    from smmp.registry import default_registry

    planner = default_registry().create("task_planner", Choice(name, params or {}), where)
    if not isinstance(planner, TaskPlanner):
        raise SmmpError(f"task_planner {name!r}: component does not provide solve(domain, problem, timeout)")
    return planner


def domains_dir() -> Path:
    """The directory holding smmp's PDDL domains (installed with the package)."""
    from smmp.locate import shipped_domains_dir

    return shipped_domains_dir()


def domain_path(name: str) -> Path:
    """Path of a bundled domain by name, e.g. ``akr``, ``separated``, ``rearrange-akr``."""
    path = domains_dir() / f"{name}.pddl"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in domains_dir().glob("*.pddl")))
        raise SmmpError(f"domain {name!r}: no such bundled domain; known: {known}")
    return path


# -- identical inputs, one search ---------------------------------------------------------

_CACHE: dict[str, TaskPlanResult] = {}
#: environment variable naming a folder where solved task plans are kept across processes
#: (one JSON file per :func:`plan_key`); unset, plans are cached in the process only
CACHE_DIR_ENV = "SMMP_TASK_PLAN_CACHE"
_DISK_FORMAT = 1  # of a cache file; a file of another format is a miss


def plan_key(domain_path: str | Path, problem_path: str | Path, planner: str, params: Any) -> str:
    """Content address of a task-planning call: the domain's and the problem's bytes and the
    planner's name and parameters (``repr`` of the resolved choice)."""
    import hashlib

    h = hashlib.sha256()
    for part in (Path(domain_path).read_bytes(), Path(problem_path).read_bytes(), planner.encode(),
                 repr(sorted(dict(params).items())).encode()):
        h.update(len(part).to_bytes(8, "little") + part)
    return h.hexdigest()


def _disk_cache() -> Path | None:
    import os

    folder = os.environ.get(CACHE_DIR_ENV, "").strip()
    return Path(folder).expanduser() if folder else None


def _load(folder: Path, key: str) -> TaskPlanResult | None:
    """The solved plan kept under ``key``, or None: no file, or one that is unreadable, of
    another format or not a solved plan (a damaged cache entry is a miss, never an error)."""
    import json

    try:
        data = json.loads((folder / f"{key}.json").read_text())
        if data.get("format") != _DISK_FORMAT or data.get("key") != key:
            return None
        result = TaskPlanResult.from_dict(data["result"])
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return result if result.solved and result.actions else None


def _store(folder: Path, key: str, result: TaskPlanResult) -> None:
    import json

    from smmp.outputs import write_atomic

    try:
        write_atomic(folder / f"{key}.json", json.dumps({"format": _DISK_FORMAT, "key": key,
                                                         "result": result.to_dict()}, indent=1))
    except OSError as exc:
        raise SmmpError(f"{CACHE_DIR_ENV}={folder}: cannot write the task-plan cache: {exc.strerror or exc}") from None


def solve_cached(planner: TaskPlanner, params: Any, domain_path: str | Path, problem_path: str | Path,
                 timeout: float | None = None) -> tuple[TaskPlanResult, str]:
    """``planner.solve`` once per content (:func:`plan_key`): in this process and, when
    ``$SMMP_TASK_PLAN_CACHE`` names a folder, across processes. Returns the result and where
    it came from: ``"memory"``, ``"disk"`` or ``""`` (searched now). Only solved results are
    kept: a timeout may go otherwise next time. The same PDDL gives the same plan, so a
    benchmark's trials (and a worker's) search once; the plan is still bound to the scene
    (objects, grasps, goals checked) on every use."""
    key = plan_key(domain_path, problem_path, planner.name, params)
    if key in _CACHE:
        return _CACHE[key], "memory"
    folder = _disk_cache()
    if folder is not None:
        kept = _load(folder, key)
        if kept is not None:
            _CACHE[key] = kept
            return kept, "disk"
    result = planner.solve(domain_path, problem_path, timeout=timeout)
    if result.solved:
        _CACHE[key] = result
        if folder is not None:
            _store(folder, key, result)
    return result, ""
