"""``smmp show`` replays a result file from above: figure and HTML page."""

import json

import numpy as np

from smmp.locate import find_problem, scene_hash
from smmp.orchestrator import RESULT_VERSION
from smmp.problem import load_problem
from smmp.show import footprint, frames
from smmp.kinematics.tree import Box

from .conftest import run_cli


def test_footprint_of_a_turned_box_is_its_rotated_rectangle():
    pose = np.eye(4)
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    pose[:2, :2] = [[c, -s], [s, c]]
    poly = footprint(Box((2.0, 2.0, 1.0)), pose)
    assert len(poly) == 4
    assert np.allclose(sorted(np.abs(poly).max(axis=1)), [np.sqrt(2)] * 4)


def hand_made_result():
    """A two-waypoint 'plan' driving the base 1 m along x (no planner needed)."""
    problem = load_problem(find_problem("door_corridor"))
    names = ["base_x", "base_y", "base_yaw", *problem.robot.arm_joints]
    home = [problem.robot.home[j] for j in problem.robot.arm_joints]
    wps = [[-2.0, 0.0, 0.0, *home], [-1.0, 0.0, 0.0, *home]]
    return problem, {"version": RESULT_VERSION, "problem_hash": scene_hash(problem.folder),
                     "problem": "door_corridor", "method": "hand", "seed": 0, "start": [-2.0, 0.0, 0.0],
                     "success": False, "failure_reason": "x: test", "steps": [
                         {"action": "pick-akr(door, handle)", "verb": "pick-akr", "object": "door",
                          "param": "handle", "success": False,
                          "trajectory": {"joint_names": names, "waypoints": wps}}]}


def test_frames_follow_the_trajectory():
    problem, result = hand_made_result()
    fr = frames(problem, result)
    assert len(fr) == 2
    assert np.allclose(fr[1].base, [-1.0, 0.0, 0.0])
    # the base footprint moved by 1 m
    assert np.isclose(fr[1].robot[0][:, 0].mean() - fr[0].robot[0][:, 0].mean(), 1.0)


def test_show_command_writes_figure_and_page(tmp_path):
    _, result = hand_made_result()
    path = tmp_path / "r.json"
    path.write_text(json.dumps(result))
    status, out, err = run_cli("show", str(path))
    assert status == 0, err
    for ext in ("png", "pdf", "html"):
        assert (tmp_path / f"r.{ext}").stat().st_size > 0
    assert "MeshCat.Viewer" in (tmp_path / "r.html").read_text()


def test_show_rejects_a_non_result_file(tmp_path):
    bad = tmp_path / "x.json"
    bad.write_text("{}")
    status, _, err = run_cli("show", str(bad))
    assert status == 2 and "not an smmp plan result" in err and err.count("\n") == 1
