"""Run one planner call in its own process with its own temporary working directory.

Fast Downward writes ``output.sas`` into the process's current directory, so two calls in
one process (or one directory) would clash. Each call therefore runs in a child forked by a
planner server (:mod:`.server`, one per owning process, started on first use), which has
Unified Planning and the engines imported already: a call costs a fork, not a 1-2 s import.
The child ``chdir``s into a fresh temporary directory; the caller's working directory is
never touched, so any number of threads may call :func:`run_isolated` at once. Unlike
``multiprocessing``'s spawn/forkserver start methods, nothing re-imports the caller's main
module, so scripts without an ``if __name__ == "__main__"`` guard work.

If a child has not finished by ``hard_timeout`` it is sent SIGTERM (its handler kills the
engine's process group), then SIGKILL.
"""

from __future__ import annotations

import itertools
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import threading

from smmp.errors import SmmpError

from smmp_taskplan.server import RESULT, read_message, write_message


class WorkerCrashed(RuntimeError):
    """The worker died or raised something that is not a user error."""


class HardTimeout(RuntimeError):
    """The worker did not finish within the hard time limit and was killed."""


class _Server:
    """Client side of one planner server process."""

    def __init__(self) -> None:
        self.pid = os.getpid()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "smmp_taskplan.server"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
            start_new_session=True)
        self.write_lock = threading.Lock()
        self.state_lock = threading.Lock()
        self.ids = itertools.count()
        self.waiting: dict[int, list] = {}  # id -> [event, exit code]
        self.alive = True
        threading.Thread(target=self._read, name="smmp-planner-server", daemon=True).start()

    def _read(self) -> None:
        while True:
            try:
                msg = read_message(self.proc.stdout)
            except Exception:  # noqa: BLE001
                msg = None
            if msg is None:
                break
            _, req, code = msg
            with self.state_lock:
                slot = self.waiting.get(req)
            if slot is not None:
                slot[1] = code
                slot[0].set()
        with self.state_lock:
            self.alive = False
            for slot in self.waiting.values():
                slot[0].set()

    def _send(self, msg) -> None:
        with self.write_lock:
            write_message(self.proc.stdin, msg)

    def run(self, func, args, workdir: str, hard_timeout: float) -> int | None:
        """Exit code of the child, or None on a hard timeout."""
        req = next(self.ids)
        slot = [threading.Event(), None]
        with self.state_lock:
            if not self.alive:
                raise WorkerCrashed("planner server is not running")
            self.waiting[req] = slot
        try:
            self._send(("run", req, workdir, func, args))
            if not slot[0].wait(hard_timeout):
                self._send(("kill", req))
                slot[0].wait(10)
                return None
            if not self.alive and slot[1] is None:
                raise WorkerCrashed("planner server exited")
            return slot[1]
        finally:
            with self.state_lock:
                self.waiting.pop(req, None)


_server: _Server | None = None
_server_lock = threading.Lock()


def _get_server() -> _Server:
    global _server
    with _server_lock:
        if _server is None or _server.pid != os.getpid() or not _server.alive:
            _server = _Server()
        return _server


def run_isolated(func, args: tuple, hard_timeout: float):
    """``func(*args)`` in a forked child with a private temporary CWD; returns its value.

    Re-raises a :class:`SmmpError` from the child; raises :class:`HardTimeout` or
    :class:`WorkerCrashed` otherwise.
    """
    workdir = tempfile.mkdtemp(prefix="smmp-task-")
    try:
        code = _get_server().run(func, args, workdir, hard_timeout)
        if code is None:
            raise HardTimeout(f"no answer after {hard_timeout:.1f} s")
        try:
            with open(os.path.join(workdir, RESULT), "rb") as f:
                kind, value = pickle.load(f)
        except FileNotFoundError:
            raise WorkerCrashed(f"planner worker exited with code {code} and no result") from None
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    if kind == "user":
        raise SmmpError(value)
    if kind == "crash":
        raise WorkerCrashed(value)
    return value
