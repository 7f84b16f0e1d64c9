"""The long-horizon scenarios of issue "Long-horizon SMMP": their geometry says what their
README says, and each plans end to end from its PDDL through `smmp plan` (one seed).

Each folder's README.md gives every number and its reason.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from smmp import find_problem
from smmp.problem import load_problem
from tests.collision_util import object_clearance, tcp_height_bound


def load(name):
    return load_problem(find_problem(name))


def planned_ok(planned, name: str) -> dict:
    """The result of `smmp plan NAME --seed 0`, which must have succeeded from its PDDL."""
    result = json.loads(planned(name).read_text())
    assert result["success"], result["failure_reason"]
    assert result["task_plan"]["source"] == "task_planner"
    return result


# -- stick_closet ---------------------------------------------------------------------------

def test_stick_closet_door_is_beyond_the_gripper_but_not_beyond_the_pole():
    p = load("stick_closet")
    door, pole = p.object("upper_door"), p.object("pole")
    panel = door.tree.links["panel"].geometries[0]
    lowest = (door.link_poses()["panel"] @ panel.origin)[2, 3] - panel.shape.size[2] / 2
    fingertips = 0.015  # past the tcp (docs/problem-format.md: tips 0.165 m, tcp 0.15 m from the flange)
    assert lowest > tcp_height_bound(p.robot) + fingertips + 0.05
    assert not any(g.tool is None for g in door.grasps.values())  # only the pole's tip touches the door
    tip = pole.link_poses()
    length = np.linalg.norm(tip[pole.tip][:3, 3] - tip["grip"][:3, 3])
    assert length == pytest.approx(1.10)


def test_stick_closet_door_swings_shut_without_touching_the_cabinet():
    p = load("stick_closet")
    start = p.object("upper_door").joints["door_hinge"]
    for a in np.linspace(start, 0.0, 30):
        d, other = object_clearance(p, "upper_door", {"door_hinge": float(a)})
        assert d > 0.003, f"hinge {a:.3f}: {other} at {d:.4f} m"
    d, _ = object_clearance(p, "upper_door", {"door_hinge": 0.0})
    assert d < 0.01  # shut: the panel 5 mm in front of the cabinet's edges


def test_stick_closet_pole_lies_on_the_side_table_with_its_grip_overhanging():
    p = load("stick_closet")
    d, other = object_clearance(p, "pole")
    assert other == "side_table" and 0.0 < d <= 0.003
    table = p.scene.obstacles["side_table"]
    grip = p.object("pole").link_poses()["grip"][:3, 3]
    edge = table.pose[0, 3] - table.shape.size[0] / 2
    assert edge - grip[0] >= 0.3  # the fingers close on the pole 0.3 m or more from the table


def test_stick_closet_plans_from_its_pddl(planned):
    result = planned_ok(planned, "stick_closet")
    assert result["actions"] == ["pick-akr(pole, handle)", "pick-akr(upper_door, push)",
                                 "place-akr(upper_door, closed)", "place-akr(pole, on_table)"]
