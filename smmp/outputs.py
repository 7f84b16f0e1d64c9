"""Output files: checked for writability before any work, written atomically.

``--out`` is checked up front (:func:`check_output_file`, :func:`check_output_dir`), so a
plan that took minutes is never lost to a parent that is a file or a read-only folder.
:func:`write_atomic` writes a temporary file next to the target, flushes and fsyncs it and
renames it over the target: a reader sees the old file or the new one, never half of one.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from smmp.errors import SmmpError


def _existing_ancestor(path: Path) -> Path:
    p = path
    while not p.exists() and p.parent != p:
        p = p.parent
    return p


def _check_dir_writable(folder: Path, what: str, given: Path) -> None:
    """``folder`` or its nearest existing ancestor is a folder we can create files in."""
    anc = _existing_ancestor(folder)
    if not anc.is_dir():
        raise SmmpError(f"{what} {given}: {anc} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".smmp-probe-", dir=anc)
    except OSError as exc:
        raise SmmpError(f"{what} {given}: cannot write in {anc} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)


def check_output_file(path: str | Path, what: str = "--out") -> Path:
    """``path`` can be written as a file (its folders are made later); else one line."""
    path = Path(path)
    if path.is_dir():
        raise SmmpError(f"{what} {path}: is a folder; give a file name")
    if path.exists() and not os.access(path, os.W_OK):
        raise SmmpError(f"{what} {path}: file is not writable")
    _check_dir_writable(path.parent, what, path)
    return path


def check_output_dir(path: str | Path, what: str = "--out") -> Path:
    """``path`` is (or can be made) a folder we can write in; else one line."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise SmmpError(f"{what} {path}: is a file, not a folder")
    _check_dir_writable(path, what, path)
    return path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder + rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path
