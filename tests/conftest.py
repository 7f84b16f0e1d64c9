import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def root() -> Path:
    return ROOT


def run_cli(*argv: str, cwd: Path = ROOT, env: dict | None = None) -> tuple[int, str, str]:
    """Run the real console script in a subprocess (from ``cwd``, the checkout by default);
    returns (status, stdout, stderr)."""
    import os
    import subprocess

    exe = Path(sys.executable).with_name("smmp")
    proc = subprocess.run([str(exe), *argv], capture_output=True, text=True, cwd=cwd, timeout=600,
                          env={**os.environ, **(env or {})})
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture(scope="session")
def planned():
    """``planned(problem)``: path of a result file of ``smmp plan PROBLEM --seed 0``, planned
    once per test session (the replay, export and browser tests share it)."""
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="smmp-planned-"))
    cache: dict[str, Path] = {}

    def get(problem: str) -> Path:
        if problem not in cache:
            out = folder / f"{problem}.json"
            status, _, err = run_cli("plan", problem, "--seed", "0", "--out", str(out))
            assert status == 0, err
            cache[problem] = out
        return cache[problem]

    return get
