"""The CLI through its real entry point: help, and one-line errors with status 2."""

from .conftest import run_cli
from smmp.cli import COMMANDS


def test_help_describes_every_command():
    status, out, _ = run_cli("--help")
    assert status == 0
    for name in COMMANDS:
        assert name.replace("_", "-") in out


def test_stack_error_is_one_line_exit_2(tmp_path):
    if "plan" not in COMMANDS:
        return
    bad = tmp_path / "bad.toml"
    bad.write_text("[motion_backend\n")
    status, out, err = run_cli("plan", "problems/door_corridor", "--stack", str(bad))
    assert status == 2
    assert err.count("\n") == 1 and "invalid TOML" in err and "Traceback" not in err
