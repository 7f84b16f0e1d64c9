"""The README's quick start is exactly what CI runs."""

import re

from .conftest import ROOT


def quick_start_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## Quick start\s+```bash\n(.*?)```", text, re.S)
    assert block, "README has no quick-start bash block"
    return [line.strip() for line in block.group(1).splitlines() if line.strip()]


def test_quick_start_has_install_main_job_and_tests():
    cmds = quick_start_commands()
    assert len(cmds) == 3
    assert cmds[0].startswith("pip install")
    assert "pytest" in cmds[2]


def test_ci_runs_the_quick_start_verbatim():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    for cmd in quick_start_commands():
        assert cmd in [line.strip() for line in ci], f"{cmd!r} is not a line of .ci/run"
