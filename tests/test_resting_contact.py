"""Resting contact: a placed object may touch the support its goal names, within
RESTING_TOLERANCE; everything else keeps the safety distance."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from smmp import Failure, Planner, PlanningSettings
from smmp.kinematics.collision import pair_distances
from smmp.validate import RESTING_TOLERANCE

BOX = Path(__file__).parent / "data" / "problems" / "box_on_table"


def variant(tmp_path: Path, goal_z: float) -> Path:
    """The box scene with the goal's box centre at ``goal_z`` (table top 0.6, half height 0.06)."""
    folder = tmp_path / "box"
    shutil.copytree(BOX, folder)
    scene = folder / "scene.toml"
    scene.write_text(scene.read_text().replace("xyz = [1.2, 1.0, 0.662]", f"xyz = [1.2, 1.0, {goal_z}]"))
    return folder


def test_a_box_placed_2_mm_above_the_table_validates():
    planner = Planner(BOX)
    result = planner.plan(seed=0)
    assert result.success, result.failure_reason
    place = result.steps[1]
    ap = planner.action_problem(1, planner.world_after(planner.action_problem(0, start=result.start),
                                                       planner.initial_world(result.start),
                                                       result.steps[0].trajectory.waypoints[-1]))
    assert ap.problem.resting_pairs, "the goal's support gives resting pairs"
    assert Planner.validate(ap, place.trajectory).success
    end = pair_distances(ap.problem.akr.compiled, place.trajectory.waypoints[-1], list(ap.problem.resting_pairs))
    assert -RESTING_TOLERANCE <= end.distance.min() < ap.problem.safety_distance  # closer than the margin


def test_a_box_sunk_1_cm_into_the_table_is_rejected(tmp_path):
    """No pick the plan backtracks to gives the place a goal (two backtracks: by default
    the plan would go on trying picks until its budget is spent)."""
    result = Planner(variant(tmp_path, 0.65), settings=PlanningSettings(backtracks=2)).plan(seed=0)
    assert not result.success and result.failure is Failure.NO_GOAL
    assert "table_b" in result.failure_reason


def test_a_plan_out_of_budget_says_what_it_was_backtracking_from(tmp_path):
    result = Planner(variant(tmp_path, 0.65), settings=PlanningSettings(time_budget=5.0)).plan(seed=0)
    assert not result.success and result.failure is Failure.TIMEOUT
    assert result.steps[-1].info["backtracks"] >= 1
    assert "last failed: no-goal" in result.failure_reason and "table_b" in result.failure_reason


def test_without_a_named_support_the_margin_keeps_the_box_off_the_table(tmp_path):
    folder = variant(tmp_path, 0.662)
    scene = folder / "scene.toml"
    scene.write_text(scene.read_text().replace('support = "table_b"\n', ""))
    planner = Planner(folder, settings=PlanningSettings(backtracks=2))
    assert planner.action_problem(0, start=(-1.2, 0.0, 0.0)).problem.resting_pairs == ()
    assert not planner.plan(seed=0).success


@pytest.mark.parametrize("support", ["table_c", "box"])
def test_a_support_must_be_another_obstacle_or_object(tmp_path, support):
    from smmp.errors import SmmpError
    from smmp.problem import load_problem

    folder = variant(tmp_path, 0.662)
    scene = folder / "scene.toml"
    scene.write_text(scene.read_text().replace('support = "table_b"', f'support = "{support}"'))
    with pytest.raises(SmmpError, match=r"objects\.box\.goals\.on_table_b\.support: no obstacle or other object"):
        load_problem(folder)


def test_the_shipped_rigid_pick_place_plans_from_its_pddl():
    """The smallest scene to copy: task-planned (no pinned actions), placed on its support."""
    planner = Planner("rigid_pick_place")
    assert planner.problem.actions is None and planner.task_plan().record["source"] == "task_planner"
    result = planner.plan(seed=0)
    assert result.success, result.failure_reason
    assert [str(s.action) for s in result.steps] == ["pick-akr(box, top)", "place-akr(box, on_table_b)"]
