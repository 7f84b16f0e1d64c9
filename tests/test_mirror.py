"""The mirrored door_corridor (hinged on the other jamb) is an exact mirror image: the same
scene of the other hand. The benchmark of it is in docs/benchmarks.md."""

import numpy as np

from smmp import Planner
from smmp.locate import find_problem

from .mirror import mirror_problem

M = np.diag([1.0, -1.0, 1.0])


def test_the_mirror_is_the_door_of_the_other_hand(tmp_path):
    original = Planner("door_corridor")
    mirrored = Planner(mirror_problem(find_problem("door_corridor"), tmp_path / "door_mirrored"))
    a, b = original.problem, mirrored.problem
    for name, ob in a.scene.obstacles.items():  # every wall reflected in y = 0
        assert np.allclose(b.scene.obstacles[name].pose[:3, 3], M @ ob.pose[:3, 3])
    door_a, door_b = a.object("door"), b.object("door")
    for q in (0.0, 0.7, 1.5):  # the same hinge angle opens both doors into the room, mirrored
        pa, pb = door_a.link_poses({"hinge": q}), door_b.link_poses({"hinge": q})
        for link in pa:
            assert np.allclose(pb[link][:3, 3], M @ pa[link][:3, 3], atol=1e-9)
            assert np.allclose(pb[link][:3, :3], M @ pa[link][:3, :3] @ M, atol=1e-9)
    assert door_b.goals["opened"].joints == {"hinge": 1.5}
    start = mirrored.sample_start(0)
    assert b.start.contains(*start)
    ap = mirrored.action_problem(0, start=start)  # the pick sees the handle on the other side
    assert np.isclose(ap.problem.goal.pose[1, 3], -original.action_problem(0, start=start).problem.goal.pose[1, 3])
