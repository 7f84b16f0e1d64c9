import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def root() -> Path:
    return ROOT


def run_cli(*argv: str) -> tuple[int, str, str]:
    """Run the real console script in a subprocess; returns (status, stdout, stderr)."""
    import subprocess

    exe = Path(sys.executable).with_name("smmp")
    proc = subprocess.run([str(exe), *argv], capture_output=True, text=True, cwd=ROOT, timeout=600)
    return proc.returncode, proc.stdout, proc.stderr
