"""Where benchmark trials run: one small interface, two executors.

An executor takes :class:`Job` s (a trial, its stack spec, the planning settings) and
yields ``(job, result)`` as each trial finishes, in any order; the driver
(:func:`smmp.benchmark.run_benchmark`) writes every result to ``trials.jsonl`` as it
arrives. Every trial runs in a process other than the driver's, so a trial that segfaults,
aborts or is killed for memory (a C++ extension gone wrong: OMPL, coal, pinocchio) ends
as a failed trial of kind ``crash`` and the run goes on.

- :class:`LocalPool`: ``workers`` processes on this machine, one trial each at a time,
  forked from the driver (which has loaded the registry already) when it runs no other
  thread, else from a fork server. A worker keeps its imports and its task-plan cache
  from trial to trial; one that dies is replaced.
- :class:`RayExecutor`: every trial a Ray task (one CPU), on an existing cluster
  (``address``) or a local Ray instance of ``workers`` CPUs. Problem folders travel with
  the tasks, so nodes need smmp and the stack's plugins installed, not the driver's files.
"""

from __future__ import annotations

import multiprocessing
import signal
import tempfile
import threading
import time
from collections import deque
from dataclasses import dataclass, replace
from multiprocessing.connection import wait
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Iterator, Protocol

from smmp.errors import SmmpError
from smmp.motion import Failure

if TYPE_CHECKING:
    from smmp.actions import PlanningSettings
    from smmp.benchmark import Trial

EXECUTORS = ("local", "ray")
RAY_INSTALL = 'pip install "smmp[ray]" (in a checkout: pip install -e ".[ray]")'


@dataclass(frozen=True)
class Job:
    """One trial to run: what :func:`smmp.benchmark.run_trial` takes."""

    trial: Trial
    stack: dict  # the stack spec: {"data": stack table, "where": its file or method, ...}
    settings: PlanningSettings


class Executor(Protocol):
    def run(self, jobs: Iterable[Job]) -> Iterator[tuple[Job, dict]]:
        """Run every job; yield each with its result as it finishes (a crashed trial's
        result is :func:`crashed`)."""


def crashed(job: Job, how: str, elapsed: float = 0.0) -> dict:
    """The result of a trial whose process died ``elapsed`` seconds after it started."""
    from smmp.benchmark import failed_trial

    return {**failed_trial(job.trial, f"crash: {how}", kind=Failure.CRASH.value), "planning_time_s": round(elapsed, 6)}


def exit_text(exitcode: int | None) -> str:
    """How a process ended, in words (``exitcode`` as :class:`multiprocessing.Process` gives it)."""
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        why = {"SIGKILL": " (killed: out of memory?)", "SIGSEGV": " (a segmentation fault)",
               "SIGABRT": " (aborted)"}.get(name, "")
        return f"the trial's process was killed by {name}{why}"
    return f"the trial's process exited with status {exitcode}"


# -- local worker processes ----------------------------------------------------------------

def _serve(conn) -> None:
    """A worker: run the jobs the driver sends until it sends None (or goes away)."""
    from smmp.benchmark import run_trial

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's to handle
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        conn.send(run_trial(job.trial, job.stack, job.settings))


class _Worker:
    def __init__(self, ctx):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child,), daemon=True)
        self.process.start()
        child.close()
        self.job: Job | None = None
        self.started = 0.0

    def stop(self, now: bool = False) -> None:
        """Let the worker finish (``now``: end it, mid-trial)."""
        try:
            self.conn.send(None)
        except (OSError, ValueError):
            pass
        self.process.join(timeout=0 if now else 5)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join()
        self.conn.close()


class LocalPool:
    """``workers`` worker processes on this machine; see the module's docstring."""

    def __init__(self, workers: int):
        self.workers = max(1, int(workers))

    def run(self, jobs: Iterable[Job]) -> Iterator[tuple[Job, dict]]:
        # forking a process with threads can deadlock the child; a single-threaded one is safe
        ctx = multiprocessing.get_context("fork" if threading.active_count() == 1 else "forkserver")
        queue = deque(jobs)
        idle: list[_Worker] = []
        busy: list[_Worker] = []
        try:
            while queue or busy:
                while queue and len(busy) < self.workers:
                    worker = idle.pop() if idle else _Worker(ctx)
                    worker.job, worker.started = queue.popleft(), time.perf_counter()
                    worker.conn.send(worker.job)
                    busy.append(worker)
                ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
                for worker in [w for w in busy if w.conn in ready or w.process.sentinel in ready]:
                    job, result = worker.job, None
                    try:
                        if worker.conn.poll():
                            result = worker.conn.recv()
                    except (EOFError, OSError):
                        pass
                    busy.remove(worker)
                    if result is None:  # it died with the trial
                        worker.process.join()
                        result = crashed(job, exit_text(worker.process.exitcode), time.perf_counter() - worker.started)
                        worker.conn.close()
                    else:
                        idle.append(worker)
                    yield job, result
        finally:  # normally every worker is idle here; after an interrupt the busy ones end mid-trial
            for worker in idle:
                worker.stop()
            for worker in busy:
                worker.stop(now=True)


# -- Ray -------------------------------------------------------------------------------------

def _ray():
    try:
        import ray
    except ImportError:
        raise SmmpError(f"--executor ray: Ray is not installed; install it with {RAY_INSTALL}") from None
    return ray


def _ray_trial(job: Job, problem_hash: str, files: dict[str, bytes]) -> dict:
    """A Ray task: the job's trial, on the driver's problem folder when this node has it (same
    content), else on a copy rebuilt from ``files``."""
    from smmp.benchmark import run_trial
    from smmp.locate import scene_hash

    folder = Path(job.trial.problem)
    if not (folder.is_dir() and scene_hash(folder) == problem_hash):
        folder = Path(tempfile.gettempdir()) / "smmp-problems" / problem_hash.removeprefix("sha256:")[:16] / folder.name
        if not (folder.is_dir() and scene_hash(folder) == problem_hash):
            for rel, data in files.items():
                (folder / rel).parent.mkdir(parents=True, exist_ok=True)
                (folder / rel).write_bytes(data)
    return run_trial(replace(job.trial, problem=str(folder)), job.stack, job.settings)


class RayExecutor:
    """Every trial a Ray task; see the module's docstring."""

    def __init__(self, workers: int, address: str | None = None):
        self.ray = _ray()
        self.workers = max(1, int(workers))
        self.address = address

    def run(self, jobs: Iterable[Job]) -> Iterator[tuple[Job, dict]]:
        from smmp.locate import problem_files, scene_hash

        ray = self.ray
        started = not ray.is_initialized()
        if started:
            if self.address:
                ray.init(address=self.address, logging_level="WARNING", log_to_driver=False)
            else:
                ray.init(num_cpus=self.workers, logging_level="WARNING", log_to_driver=False,
                         include_dashboard=False)
        task = ray.remote(num_cpus=1, max_retries=0)(_ray_trial)
        shipped: dict[str, tuple[str, object]] = {}
        pending = {}
        try:
            for job in jobs:
                problem = job.trial.problem
                if problem not in shipped:
                    shipped[problem] = (scene_hash(problem), ray.put(problem_files(problem)))
                digest, files = shipped[problem]
                pending[task.remote(job, digest, files)] = job
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    job = pending.pop(ref)
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayTaskError as exc:  # raised inside the task, outside run_trial
                        from smmp.benchmark import failed_trial

                        result = failed_trial(job.trial, f"{type(exc.cause).__name__}: {exc.cause}")
                    except ray.exceptions.RayError as exc:  # the worker died: crashed, killed, lost node
                        result = crashed(job, f"the Ray worker died ({type(exc).__name__})")
                    else:
                        result = {**result, "problem_path": str(Path(job.trial.problem).resolve())}
                    yield job, result
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
            if started:
                ray.shutdown()


def make_executor(name: str, workers: int, address: str | None = None) -> Executor:
    """The executor ``--executor NAME`` selects (``address``: a Ray cluster's, ray only)."""
    if name not in EXECUTORS:
        raise SmmpError(f"--executor: unknown executor {name!r}; allowed: {', '.join(EXECUTORS)}")
    if address is not None and name != "ray":
        raise SmmpError("--address: only with --executor ray (the Ray cluster to run on)")
    return RayExecutor(workers, address) if name == "ray" else LocalPool(workers)
