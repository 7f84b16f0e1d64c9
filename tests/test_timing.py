"""Timed trajectories (TOPP-RA) and ``smmp export``: limits held, path kept, files well formed."""

import json

import numpy as np
import pytest

from smmp.errors import SmmpError
from smmp.motion import Trajectory
from smmp.locate import find_problem
from smmp.problem import load_problem
from smmp.replay import replay
from smmp.timing import ACCEL_RAMP_S, acceleration_limits, interpolate_waypoints, time_parameterise
from smmp.validate import validate

from .conftest import run_cli

PROBLEMS = ("door_corridor", "kitchen_drawer")


@pytest.fixture(scope="module")
def exported(planned, tmp_path_factory):
    """problem -> (result dict, exported JSON dict), via the real CLI."""
    out = {}
    folder = tmp_path_factory.mktemp("export")
    for name in PROBLEMS:
        path = folder / f"{name}.json"
        status, _, err = run_cli("export", str(planned(name)), "--format", "json", "--out", str(path))
        assert status == 0, err
        out[name] = (json.loads(planned(name).read_text()), json.loads(path.read_text()))
    return out


def _times(points) -> np.ndarray:
    return np.array([p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in points])


def finite_difference_excess(times, Q, vel, acc) -> tuple[float, float]:
    """Largest |finite-difference velocity| / limit and |acceleration| / limit over samples."""
    dt = np.diff(times)
    V = np.diff(Q, axis=0) / dt[:, None]
    A = np.diff(V, axis=0) / (0.5 * (dt[1:] + dt[:-1]))[:, None]
    return float(np.max(np.abs(V) / vel)), float(np.max(np.abs(A) / acc))


@pytest.mark.parametrize("name", PROBLEMS)
def test_exported_samples_stay_within_the_limits(exported, name):
    result, doc = exported[name]
    assert len(doc["actions"]) == sum(s["success"] for s in result["steps"]) > 0
    for action in doc["actions"]:
        traj = action["trajectory"]
        times = _times(traj["points"])
        Q = np.array([p["positions"] for p in traj["points"]])
        vel = np.array(action["limits"]["velocity"], dtype=float)
        acc = np.array(action["limits"]["acceleration"], dtype=float)
        assert np.all(np.diff(times) > 0)
        assert times[-1] == pytest.approx(action["duration_s"], abs=1e-6)
        v_ratio, a_ratio = finite_difference_excess(times, Q, vel, acc)
        assert v_ratio <= 1.01 and a_ratio <= 1.01, (action["action"], v_ratio, a_ratio)
        # from rest to rest, and the exported velocities agree with the positions
        assert np.allclose(traj["points"][0]["velocities"], 0) and np.allclose(traj["points"][-1]["velocities"], 0)
        V = np.array([p["velocities"] for p in traj["points"]])
        mid = 0.5 * (V[1:] + V[:-1])
        assert np.max(np.abs(np.diff(Q, axis=0) / np.diff(times)[:, None] - mid)) < 0.05


@pytest.mark.parametrize("name", PROBLEMS)
def test_timed_path_stays_on_the_validated_path(exported, name):
    result, doc = exported[name]
    problem = load_problem(find_problem(name))
    steps = {s.index: s for s in replay(problem, result)}
    for action in doc["actions"]:
        step = steps[action["index"]]
        W = step.trajectory.waypoints
        s = np.array(action["path_index"])
        Q = np.array([p["positions"] for p in action["trajectory"]["points"]])
        assert tuple(action["trajectory"]["joint_names"]) == step.trajectory.joint_names
        assert s[0] == 0 and s[-1] == pytest.approx(len(W) - 1) and np.all(np.diff(s) >= -1e-9)
        assert np.allclose(Q[[0, -1]], W[[0, -1]], atol=1e-6)
        # within 1.5 cm (or rad) of the piecewise-linear path the validator checked ...
        assert np.max(np.abs(Q - interpolate_waypoints(W, s))) < 0.015
        # ... and the validator accepts the timed samples themselves
        check = validate(step.problem, Trajectory(list(step.trajectory.joint_names), Q))
        assert check.success, check.reason


def test_rest_to_rest_motion_of_one_joint_takes_the_bang_bang_time():
    # 1 m at 1 m/s and 1 m/s^2: accelerate for 1 s, decelerate for 1 s (98 % of the limits planned)
    traj = Trajectory(["x"], np.linspace(0.0, 1.0, 6)[:, None])
    tt = time_parameterise(traj, [1.0], [1.0])
    assert tt.duration == pytest.approx(2.0 / np.sqrt(0.98), rel=0.02)
    assert np.max(np.abs(tt.velocities)) <= 1.0 and np.max(np.abs(tt.accelerations)) <= 1.0 + 1e-9
    with pytest.raises((ValueError, AttributeError)):
        tt.positions[0, 0] = 5.0  # read-only samples
    with pytest.raises(AttributeError):
        tt.times = None  # frozen


def test_velocity_limit_binds_a_long_motion():
    traj = Trajectory(["x"], np.linspace(0.0, 10.0, 11)[:, None])
    tt = time_parameterise(traj, [1.0], [10.0])
    assert np.max(np.abs(tt.velocities)) == pytest.approx(0.98, rel=0.01)
    assert 10.0 / 0.98 < tt.duration < 10.0 / 0.98 + 0.3


def test_bad_limits_are_user_errors():
    traj = Trajectory(["x", "y"], np.array([[0.0, 0.0], [1.0, 1.0]]))
    with pytest.raises(SmmpError, match="2 joints but 1 velocity"):
        time_parameterise(traj, [1.0], [1.0, 1.0])
    with pytest.raises(SmmpError, match="positive"):
        time_parameterise(traj, [1.0, 0.0], [1.0, 1.0])


def test_undeclared_accelerations_follow_the_documented_rule():
    acc = acceleration_limits(["a", "b"], [3.14, 5.0], {"b": 2.0})
    assert acc[0] == pytest.approx(3.14 / ACCEL_RAMP_S) and acc[1] == 2.0


def test_export_csv_and_recorded_durations(planned, tmp_path):
    result = tmp_path / "door.json"
    result.write_text(planned("door_corridor").read_text())
    out = tmp_path / "door.csv"
    status, _, err = run_cli("export", str(result), "--format", "csv", "--out", str(out), "--record-durations")
    assert status == 0, err
    lines = out.read_text().splitlines()
    assert lines[0] == "action_index,action,time_s,path_index,joint,position,velocity,acceleration"
    assert any(",hinge," in line for line in lines)
    steps = json.loads(result.read_text())["steps"]
    assert all(s["duration_s"] > 0 for s in steps if s["success"])


@pytest.mark.parametrize("args, message", [
    (("--format", "xml"), "--format 'xml': expected one of csv, json"),
    (("--dt", "0"), "--dt 0.0: expected a positive"),
])
def test_export_rejects_bad_options(planned, args, message):
    status, _, err = run_cli("export", str(planned("door_corridor")), *args)
    assert status == 2 and message in err and err.count("\n") == 1


def test_export_rejects_a_malformed_result(tmp_path):
    bad = tmp_path / "bad.json"
    from smmp.locate import find_problem, scene_hash

    bad.write_text(json.dumps({"version": 1, "problem": "door_corridor", "method": "hand", "success": False,
                               "problem_hash": scene_hash(find_problem("door_corridor")),
                               "start": [-2, 0, 0], "steps": [
        {"action": "pick-akr(door, handle)", "verb": "pick-akr", "object": "door", "param": "handle",
         "success": True, "trajectory": {"joint_names": ["x"], "waypoints": [[0]]}}]}))
    status, _, err = run_cli("export", str(bad))
    assert status == 2 and "do not match the action's AKR" in err and err.count("\n") == 1


def test_a_long_slow_path_is_timed_within_its_limits():
    # a real household action (tests/data/timing): the interpolation scheme's TOPP-RA
    # problem is reported not controllable for it; the collocation attempts time it
    from pathlib import Path

    data = json.loads((Path(__file__).parent / "data" / "timing" / "long_slow_path.json").read_text())
    v = np.array(data["velocity"])
    a = acceleration_limits(data["joint_names"], v)
    timed = time_parameterise(Trajectory(tuple(data["joint_names"]), np.array(data["waypoints"])), v, a)
    assert timed.duration > 0
    assert np.all(np.abs(timed.velocities) <= v * 1.001) and np.all(np.abs(timed.accelerations) <= a * 1.001)
    assert np.allclose(timed.positions[0], data["waypoints"][0]) and np.allclose(timed.positions[-1], data["waypoints"][-1])
