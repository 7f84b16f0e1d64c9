"""The 3D replay page: the planner's geometry, stable scene nodes, escaped text."""

import json

import numpy as np

from smmp.locate import find_problem
from smmp.problem import load_problem
from smmp.replay import replay
from smmp.viewer3d import Segment, _capsule, geometry_keys, page



def test_every_action_draws_the_same_scene_nodes(planned):
    problem = load_problem(find_problem("door_corridor"))
    steps = replay(problem, json.loads(planned("door_corridor").read_text()))
    keys = [geometry_keys(s, set(problem.robot.tree.links)) for s in steps]
    assert len(steps) == 2 and set(keys[0]) == set(keys[1])
    assert all(len(k) == len(set(k)) for k in keys)
    assert "objects/door/handle/0" in keys[0] and "obstacles/end_wall_left" in keys[1]
    assert sum(k.startswith("robot/") for k in keys[1]) == 10  # base, 6 arm capsules, palm, 2 fingers


def test_capsule_mesh_spans_its_segment_and_radius():
    verts, faces = _capsule(0.05, 0.2)
    assert np.isclose(verts[:, 2].max(), 0.25) and np.isclose(verts[:, 2].min(), -0.25)
    assert np.isclose(np.linalg.norm(verts[:, :2], axis=1).max(), 0.05)
    assert faces.max() < len(verts)


def test_names_from_scene_files_cannot_end_the_script():
    evil = "pick-akr(</script><script>alert(1)</script>, h)"
    html = page([], [Segment(evil, 0.0, 1.0, True)], title="<b>x</b> </script>")
    assert "</script><script>alert(1)" not in html
    assert "<title>&lt;b&gt;x&lt;/b&gt; &lt;/script&gt;</title>" in html
    assert html.count("</script>") == 2  # our two script elements only


def test_show_plots_writes_joint_and_clearance_figures(planned, tmp_path):
    from .conftest import run_cli

    status, out, err = run_cli("show", str(planned("door_corridor")), "--out", str(tmp_path / "d"), "--plots")
    assert status == 0, err
    for name in ("d.png", "d.html", "d_joints.png", "d_joints.pdf", "d_clearance.png", "d_clearance.pdf"):
        assert (tmp_path / name).stat().st_size > 0


def test_clearance_is_the_smallest_pair_distance():
    from smmp.kinematics.collision import pair_distances
    from smmp.showplots import clearance

    problem = load_problem(find_problem("door_corridor"))
    from tests.test_show import hand_made_result

    _, result = hand_made_result()
    step = replay(problem, result)[0]
    d, pairs = clearance(step.compiled, step.trajectory.waypoints)
    ref = pair_distances(step.compiled, step.trajectory.waypoints[0]).distance.min()
    assert np.isclose(d[0], ref) and len(pairs) == 2 and all(p[0] for p in pairs)
