"""The CLI through its real entry point: help, and one-line errors with status 2."""

import pytest

from smmp.cli import COMMANDS

from .conftest import run_cli


def test_help_describes_every_command():
    status, out, _ = run_cli("--help")
    assert status == 0
    for name in COMMANDS:
        assert name.replace("_", "-") in out


@pytest.mark.parametrize("name", COMMANDS)
def test_every_command_has_its_own_help(name):
    status, out, _ = run_cli(name.replace("_", "-"), "--help")
    assert status == 0 and "usage: smmp" in out


@pytest.mark.parametrize("argv, fragment", [
    (("plan", "no_such_problem"), "no_such_problem"),
    (("plan", "door_corridor", "--method", "nope"), "--method: unknown method 'nope'"),
    (("plan", "door_corridor", "--start", "1,2"), "--start: expected X,Y,YAW"),
    (("plan", "door_corridor", "--stack", "tests/data/missing.toml"), "stack file not found"),
    (("plan", "door_corridor", "--time-budget", "-1"), "--time-budget: must be positive"),
    (("compare", "--problems", "nowhere"), "--problems: no problem folder 'nowhere'"),
    (("compare", "--vary", "speed=fast"), "--vary 'speed=fast'"),
    (("compare", "--trials", "0"), "--trials: must be at least 1"),
    (("compare", "--methods", "nope"), "--methods: unknown method 'nope'"),
])
def test_user_errors_are_one_line_with_status_2(argv, fragment):
    status, out, err = run_cli(*argv)
    assert status == 2, (out, err)
    assert fragment in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_bad_stack_file_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[motion_backend\n")
    status, _, err = run_cli("plan", "door_corridor", "--stack", str(bad))
    assert status == 2
    assert str(bad) in err and "invalid TOML" in err and err.count("\n") == 1


def test_compare_methods_none_runs_only_the_stack_files_and_a_clashing_name_is_refused(tmp_path):
    from smmp.cli import build_parser
    from smmp.commands.compare import stack_specs
    from smmp.errors import SmmpError
    from smmp.registry import default_registry

    mine = tmp_path / "mine.toml"
    mine.write_text('method = "akr"\n[motion_backend]\nretries = 3\n')
    args = build_parser().parse_args(["compare", "--methods", "none", "--stack", str(mine)])
    assert list(stack_specs(args, default_registry())) == ["mine"]
    clash = tmp_path / "akr.toml"
    clash.write_text('method = "akr"\n')
    args = build_parser().parse_args(["compare", "--stack", str(clash)])
    with pytest.raises(SmmpError, match="'akr' is a registered method's; rename the file"):
        stack_specs(args, default_registry())
