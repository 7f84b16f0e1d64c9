"""Stack files select components by name with checked parameters, or start from a method."""

import pytest

from smmp.errors import SmmpError
from smmp.registry import Registry, make_plugin_manager
from smmp.stack import load_stack_file, method_stack

from . import toy_plugin


@pytest.fixture
def registry():
    return Registry(make_plugin_manager(load_entry_points=False, plugins=[toy_plugin]))


def write(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


def test_method_stack_fills_defaults(registry):
    stack = method_stack(registry, "m1")
    assert stack.choices["motion_backend"].params == {"waypoints": 20, "weights": (1.0, 2.0), "verbose": False}
    assert stack.choices["initialiser"].params == {"mode": "b"}
    assert stack.choices["task_planner"].params == {"timeout": 10.0}


def test_stack_file_overrides_method(tmp_path, registry):
    stack = load_stack_file(write(tmp_path, 'method = "m1"\n[motion_backend]\nwaypoints = 40\n'), registry)
    assert stack.choices["motion_backend"].params["waypoints"] == 40
    assert stack.choices["initialiser"].params == {"mode": "b"}  # kept from the method


def test_stack_file_without_method_needs_every_kind(tmp_path, registry):
    with pytest.raises(SmmpError, match="no refiner selected"):
        load_stack_file(write(tmp_path, '[task_planner]\nname = "tp"\n[initialiser]\nname="line"\n'
                                        '[motion_backend]\nname="opt"\n'), registry)


def test_int_accepted_for_float(tmp_path, registry):
    stack = load_stack_file(write(tmp_path, 'method = "m1"\n[task_planner]\ntimeout = 3\n'), registry)
    assert stack.choices["task_planner"].params["timeout"] == 3.0


@pytest.mark.parametrize("text, fragment", [
    ('method = "m1"\n[motion_backend]\nwaypoints = "many"\n', "[motion_backend].waypoints: expected int"),
    ('method = "m1"\n[motion_backend]\nwaypoints = 2.5\n', "[motion_backend].waypoints: expected int"),
    ('method = "m1"\n[motion_backend]\nverbose = 1\n', "[motion_backend].verbose: expected bool"),
    ('method = "m1"\n[motion_backend]\nweights = [1, "x"]\n', "[motion_backend].weights: expected list[float]"),
    ('method = "m1"\n[motion_backend]\nspeed = 2\n', "unknown parameter of motion_backend 'opt'; allowed: waypoints, weights, verbose"),
    ('method = "m1"\n[initialiser]\nmode = "c"\n', "'c' is not one of: a, b"),
    ('method = "nope"\n', "method: unknown method 'nope'; allowed: m1"),
    ('method = "m1"\n[motion_backend]\nname = "rrt"\n', "[motion_backend].name: unknown motion_backend 'rrt'; allowed: opt"),
    ('method = "m1"\nplanner = "x"\n', "unknown key 'planner'; allowed: method, task_planner"),
    ('method = "m1"\nmotion_backend = "opt"\n', "motion_backend: expected a table"),
    ('method = 3\n', "method: expected a method name"),
    ('method = "m1"\n[motion_backend\n', "invalid TOML"),
])
def test_bad_stack_files_name_file_and_key(tmp_path, registry, text, fragment):
    path = write(tmp_path, text)
    with pytest.raises(SmmpError) as exc:
        load_stack_file(path, registry)
    msg = str(exc.value)
    assert fragment in msg
    assert str(path) in msg
    assert "\n" not in msg


def test_missing_stack_file(tmp_path, registry):
    with pytest.raises(SmmpError, match="stack file not found"):
        load_stack_file(tmp_path / "missing.toml", registry)
