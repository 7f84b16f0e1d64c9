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
