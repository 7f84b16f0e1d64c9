"""The planner fork server: ``python -m smmp_taskplan.server`` (started by :mod:`.isolation`).

It imports Unified Planning and the engines once, then serves requests read from stdin.
For each request it forks a child, which ``chdir``s into the request's private directory,
runs the call and leaves its pickled outcome in ``result.pickle`` there. The server is
single-threaded, so forking is safe, and it is the only writer of stdout, so replies never
interleave. It exits (killing its children) when stdin closes, i.e. when its owner exits.

Messages both ways: 4-byte big-endian length, then a pickle.
  request  ("run", id, workdir, func, args) | ("kill", id)
  reply    ("done", id, exit_code)
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import struct
import sys
import time
import traceback

RESULT = "result.pickle"


def write_message(stream, obj) -> None:
    data = pickle.dumps(obj)
    stream.write(struct.pack(">I", len(data)) + data)
    stream.flush()


def read_message(stream):
    head = _read_exact(stream, 4)
    if head is None:
        return None
    body = _read_exact(stream, struct.unpack(">I", head)[0])
    return None if body is None else pickle.loads(body)


def _read_exact(stream, n: int):
    chunks, left = [], n
    while left:
        chunk = stream.read(left)
        if not chunk:
            return None
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def _run_child(workdir: str, func, args) -> None:
    from smmp.errors import SmmpError
    from smmp_taskplan.engine import install_stop_handler

    install_stop_handler()
    try:
        os.chdir(workdir)
        outcome = ("ok", func(*args))
    except SmmpError as exc:
        outcome = ("user", str(exc))
    except BaseException:  # noqa: BLE001 - everything else goes back as a crash report
        outcome = ("crash", traceback.format_exc())
    tmp = os.path.join(workdir, RESULT + ".tmp")
    with open(tmp, "wb") as f:
        pickle.dump(outcome, f)
    os.replace(tmp, os.path.join(workdir, RESULT))


def serve(stdin, stdout) -> None:
    children: dict[int, object] = {}  # pid -> request id
    kills: dict[int, float] = {}      # pid -> time to escalate to SIGKILL
    by_id: dict[object, int] = {}
    fd = stdin.fileno()
    open_input = True
    while open_input or children:
        ready = select.select([fd], [], [], 0.005)[0] if open_input else (time.sleep(0.005) or [])
        if ready:
            msg = read_message(stdin)
            if msg is None:
                open_input = False
                for pid in children:
                    _signal(pid, signal.SIGTERM)
                    kills.setdefault(pid, time.monotonic() + 2)
            elif msg[0] == "run":
                _, req, workdir, func, args = msg
                pid = os.fork()
                if pid == 0:  # child
                    code = 0
                    try:
                        stdin.close()
                        _run_child(workdir, func, args)
                    except BaseException:  # noqa: BLE001
                        code = 1
                    finally:
                        os._exit(code)
                children[pid] = req
                by_id[req] = pid
            elif msg[0] == "kill":
                pid = by_id.get(msg[1])
                if pid in children:
                    _signal(pid, signal.SIGTERM)
                    kills.setdefault(pid, time.monotonic() + 2)
        now = time.monotonic()
        for pid, when in list(kills.items()):
            if pid in children and now > when:
                _signal(pid, signal.SIGKILL)
                kills[pid] = now + 3600
        while children:
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                break
            if pid == 0:
                break
            req = children.pop(pid, None)
            kills.pop(pid, None)
            by_id.pop(req, None)
            if open_input:
                try:
                    write_message(stdout, ("done", req, os.waitstatus_to_exitcode(status)))
                except (BrokenPipeError, OSError):
                    open_input = False


def _signal(pid: int, sig) -> None:
    try:
        os.kill(pid, sig)
    except OSError:
        pass


def main() -> None:
    import smmp_taskplan.warm  # noqa: F401  (imports UP and the engines once)

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the owner decides; Ctrl-C reaches it
    stdin = open(sys.stdin.fileno(), "rb", buffering=0, closefd=False)  # unbuffered: select() sees all input
    serve(stdin, sys.stdout.buffer)


if __name__ == "__main__":
    main()
