"""Where problems and domains are: found by name from any folder, identified by content.

A problem is named by a path (a folder or its ``scene.toml``) or by a bare name, looked up
in this order (docs/problem-format.md, "Finding problems"):

1. the current folder (``./NAME``);
2. every folder listed in the environment variable ``SMMP_PROBLEMS`` (``os.pathsep``-separated);
3. the problems shipped with smmp (``smmp/problems``, installed with the package).

A result file records the folder's absolute path and :func:`scene_hash`, a content hash of
every file the problem is made of, so a replay can find the folder again and tell when it
has changed.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from smmp.errors import SmmpError

PROBLEMS_ENV = "SMMP_PROBLEMS"
SCENE_FILE = "scene.toml"
_DATA = Path(__file__).resolve().parent


def shipped_problems_dir() -> Path:
    """The problem folders installed with smmp."""
    return _DATA / "problems"


def shipped_domains_dir() -> Path:
    """The PDDL domains installed with smmp."""
    return _DATA / "domains"


def search_path() -> list[Path]:
    """Folders searched for a problem given by name, in order."""
    extra = [Path(p) for p in os.environ.get(PROBLEMS_ENV, "").split(os.pathsep) if p.strip()]
    return [Path.cwd(), *extra, shipped_problems_dir()]


def shipped_problems() -> list[str]:
    """Names of the shipped problems."""
    return sorted(p.name for p in shipped_problems_dir().iterdir() if (p / SCENE_FILE).is_file())


def find_problem(ref: str | Path, what: str = "problem") -> Path:
    """The problem folder ``ref`` names: an existing path, else a name on :func:`search_path`."""
    path = Path(ref)
    if path.exists():
        return path
    if len(path.parts) == 1 and str(ref).strip():
        for folder in search_path():
            candidate = folder / path
            if (candidate / SCENE_FILE).is_file():
                return candidate
    looked = ", ".join(str(p) for p in search_path())
    raise SmmpError(f"{what}: no problem folder {str(ref)!r} (a path, or a name looked up in {looked}; "
                    f"shipped: {', '.join(shipped_problems())})")


def _problem_files(folder: Path) -> list[Path]:
    """The files a problem is made of: everything in its folder but READMEs, hidden files
    and caches."""
    out = []
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder)
        if not p.is_file() or any(part.startswith(".") or part == "__pycache__" for part in rel.parts):
            continue
        if rel.name.lower().startswith("readme"):
            continue
        out.append(p)
    return out


def problem_files(folder: str | Path) -> dict[str, bytes]:
    """The files the problem is made of (those :func:`scene_hash` covers), by relative path:
    what it takes to rebuild the folder elsewhere (a cluster node without it)."""
    folder = Path(folder)
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in _problem_files(folder)}


def scene_hash(folder: str | Path) -> str:
    """``sha256:<hex>`` over the relative paths and contents of the problem's files."""
    folder = Path(folder)
    h = hashlib.sha256()
    for p in _problem_files(folder):
        h.update(p.relative_to(folder).as_posix().encode() + b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return "sha256:" + h.hexdigest()


def result_problem(result: dict, where: str, override: str | Path | None = None) -> Path:
    """The problem folder a result file was planned on, checked by its content hash.

    ``override`` (``--problem``) is used when given; otherwise the folder the result
    records, or, when that has gone, the result's problem name on the search path. A folder
    whose :func:`scene_hash` differs from the recorded one is refused: replaying a plan on
    another scene would draw a plan that was never made.
    """
    recorded = result.get("problem_hash")
    name = str(result.get("problem", ""))
    if override is not None:
        folder = find_problem(override, what="--problem")
        how = f"--problem {folder}"
    else:
        path = result.get("problem_path")
        if path and (Path(path) / SCENE_FILE).is_file():
            folder, how = Path(path), f"problem folder {path}"
        else:
            try:
                folder = find_problem(name)
            except SmmpError:
                gone = f"problem folder {path} recorded in the result no longer exists and" if path else ""
                raise SmmpError(f"{where}: {gone} no problem {name!r} is on the search path; "
                                "pass --problem FOLDER") from None
            how = f"problem {name!r} found at {folder}" + (f" (the recorded {path} has gone)" if path else "")
    if recorded and scene_hash(folder) != recorded:
        raise SmmpError(f"{where}: {how}: its scene has changed since this result was planned (content hash "
                        "differs); pass --problem FOLDER with the scene it was planned on")
    return folder
