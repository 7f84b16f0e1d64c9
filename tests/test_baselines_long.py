"""The baselines on every action kind: rigid pick and place, a tool's tip at its target,
an object held with a chain constraint (a planar root pushed on the floor); and the reach
regions they derive from IK reachability where a scene gives none."""

import math

import numpy as np
import pytest

from smmp import Planner, PlanningSettings
from smmp.goals import goal_reached
from smmp.motion import Deadline
from smmp.orchestrator import action_request
from smmp.registry import default_registry
from smmp.stack import stack_from_dict
from smmp_baselines.reach import derive_region, region_of_cluster
from smmp_baselines.region import RegionGoal

RIGID_START = (-1.2, 0.0, 0.0)
# fewer region solutions than the default 50: the tests check behaviour, not rates
QUICK_REFINER = {"max_solutions": 5}


@pytest.fixture(scope="module")
def registry():
    return default_registry()


def plan(problem, registry, method, seed=0, start=None, refiner=QUICK_REFINER):
    stack = stack_from_dict({"method": method, "refiner": refiner}, registry, "test")
    return Planner(problem, stack=stack, settings=PlanningSettings(time_budget=30.0), registry=registry).plan(
        seed=seed, start=start)


@pytest.fixture(scope="module")
def rigid_bl2(registry):
    return plan("rigid_pick_place", registry, "bl2", seed=0)


def moving(W, dofs):
    return np.any(np.abs(np.diff(W[:, dofs], axis=0)) > 1e-9, axis=1)


def test_bl2_carries_a_rigid_box_and_sets_it_on_its_support(rigid_bl2):
    result = rigid_bl2
    assert result.success, result.failure_reason
    assert [s.action.verb for s in result.steps] == ["pick-akr", "place-akr"]
    place = result.steps[1]
    assert place.info["validation"]["goal_error"] <= 0.01  # the validator's verdict, recorded
    W = np.asarray(place.trajectory.waypoints)
    base, arm = moving(W, [0, 1, 2]), moving(W, list(range(3, 9)))
    assert base.any() and not np.any(base & arm)  # the base carries, then the arm places: never both
    assert not np.any(arm[: np.nonzero(base)[0].max() + 1])  # the arm holds the box as it is while carried


def test_a_scene_without_regions_gets_derived_ones_in_the_result_info(rigid_bl2):
    planner = Planner("rigid_pick_place")
    assert not any(o.regions for o in planner.problem.scene.objects.values())
    for step in rigid_bl2.steps:
        region = step.to_dict()["info"]["refiner"]["region"]
        assert region["source"] == "derived from IK reachability"
        assert region["ik_goals"] >= region["cluster"] >= 1
        assert region["x"][0] < region["x"][1] and region["y"][0] < region["y"][1]
        q = step.trajectory.waypoints[-1]
        x, y, yaw = q[:3]
        assert region["x"][0] <= x <= region["x"][1] and region["y"][0] <= y <= region["y"][1]


def test_a_scene_region_is_used_as_given():
    planner = Planner("kitchen_drawer")
    ap, request = _request(planner, 0, start=planner.sample_start(0))
    sampling = RegionGoal().region_for(request)
    assert sampling.region == ap.problem.scene.base_region == planner.problem.object("drawer").regions["reach"]
    assert sampling.info["source"] == "scene" and sampling.other_joints == {} and sampling.arms is None


def test_bl2_reaches_the_target_with_the_stick_tip(registry):
    result = plan("stick_tool_1", registry, "bl2", refiner={})  # the method as compare runs it
    assert result.success, result.failure_reason
    place = result.steps[1]
    assert place.action.param == "at_target" and place.info["refiner"]["region"]["source"].startswith("derived")


def _request(planner, index, seed=0, start=RIGID_START):
    actions = planner.task_plan().actions
    world = planner.initial_world(start)
    return action_request(planner.problem, actions, index, world, seed, PlanningSettings(), Deadline(30.0))


def test_derived_region_contains_the_ik_bases_of_its_cluster_and_is_deterministic():
    planner = Planner("rigid_pick_place")
    ap, request = _request(planner, 0)
    d = derive_region(request, goals=20, max_tries=300, collision_margin=0.02)
    assert d.region is not None and len(d.bases) >= len(d.members) >= 1
    for k in d.members:
        assert d.region.contains(*d.bases[k])
    _, again = _request(planner, 0)
    d2 = derive_region(again, goals=20, max_tries=300, collision_margin=0.02)
    assert d2.region == d.region and np.array_equal(d2.bases, d.bases)
    # the region's base poses reach the grasp: the refiner finds goals there, base inside
    _, request = _request(planner, 0, seed=3)
    sel = RegionGoal(max_solutions=3, max_tries=2000).select_goals(request)
    region = sel.info["region"]
    assert sel.goals and region["source"].startswith("derived")
    for q in sel.goals:
        assert goal_reached(ap.problem.akr, q, ap.problem.goal)
        assert region["x"][0] <= q[0] <= region["x"][1] and region["y"][0] <= q[1] <= region["y"][1]


def test_cluster_region_is_the_densest_patch_padded_and_keeps_one_yaw_interval_across_pi():
    rng = np.random.default_rng(0)
    dense = np.c_[1.0 + rng.uniform(-0.1, 0.1, (8, 2)), math.pi - 0.05 + rng.uniform(-0.2, 0.2, 8)]
    dense[:, 2] = (dense[:, 2] + math.pi) % (2 * math.pi) - math.pi  # some headings wrap to -pi
    sparse = np.array([[-2.0, 0.0, 0.0], [3.0, 3.0, 1.0]])
    bases = np.vstack([sparse, dense])
    region, members = region_of_cluster(bases, padding_xy=0.05, padding_yaw=0.1)
    assert sorted(members) == list(range(2, 10))
    assert region.x[0] == pytest.approx(dense[:, 0].min() - 0.05) and region.x[1] == pytest.approx(dense[:, 0].max() + 0.05)
    assert region.yaw[1] - region.yaw[0] < 1.0  # one short interval, not the long way round
    assert all(region.contains(*b) for b in dense) and not region.contains(*sparse[0])


PLANAR_SCENE = """
name = "cart_push"
description = "a cart whose root stays on the floor (planar), pushed by the hand"
robot = "mobile_ur5e"
actions = ["pick-akr cart top", "place-akr cart moved"]
[arena]
x = [-3.0, 3.0]
y = [-3.0, 3.0]
[start]
x = [-1.5, -1.0]
y = [-0.5, 0.5]
yaw = [0.0, 0.0]
[objects.cart]
kind = "rigid"
root = "planar"
urdf = "cart.urdf"
xyz = [1.0, 0.0, 0.251]
[objects.cart.grasps.top]
link = "cart"
xyz = [0.0, 0.0, 0.27]
rpy = [3.1415927, 0.0, 0.0]
[objects.cart.goals.moved]
link = "cart"
xyz = [1.0, 0.8, 0.251]
tolerance = 0.03
"""
CART_URDF = """<?xml version="1.0"?>
<robot name="cart"><link name="cart"><collision><origin xyz="0 0 0" rpy="0 0 0"/>
<geometry><box size="0.3 0.3 0.5"/></geometry></collision></link></robot>
"""


@pytest.mark.parametrize("method", ["bl1", "bl2"])
def test_an_object_held_with_a_chain_is_placed_by_arm_ik_along_its_path(tmp_path, registry, method):
    (tmp_path / "scene.toml").write_text(PLANAR_SCENE)
    (tmp_path / "cart.urdf").write_text(CART_URDF)
    result = plan(tmp_path, registry, method)
    assert result.success, result.failure_reason
    place = result.steps[1]
    walk = place.info["backend"]["place_walk"]
    assert walk["steps_done"] == walk["steps"]
    assert place.info["validation"]["chain_error"] < 5e-3  # the cart stayed on the floor, upright


def test_a_floating_base_gets_the_span_of_its_height_roll_and_pitch():
    from smmp.kinematics.akr import build_robot_akr
    from smmp.robot import robot_by_name
    from smmp_baselines.reach import floor_dofs, other_spans

    akr = build_robot_akr(robot_by_name("aerial_manipulator"))
    names = akr.compiled.joint_names
    assert [names[i] for i in floor_dofs(akr)] == ["base_x", "base_y", "base_yaw"]
    configs = np.zeros((3, akr.nq))
    z, pitch = names.index("base_z"), names.index("base_pitch")
    configs[:, z] = [0.9, 1.0, 1.2]
    configs[:, pitch] = [-0.1, 0.0, 0.05]
    spans = other_spans(akr, configs, padding_m=0.05, padding_rad=0.1)
    assert set(spans) == {"base_z", "base_roll", "base_pitch"}
    assert spans["base_z"] == pytest.approx((0.85, 1.25)) and spans["base_pitch"] == pytest.approx((-0.2, 0.15))


def test_bl2_lifts_the_load_along_the_base_path_where_the_arm_as_it_is_collides(tmp_path, registry):
    """table_b 0.2 m higher than table_a: carried as picked, the hand drives into it. BL2
    optimises the arm along the base path (the paper's per-waypoint collision avoidance).
    Whether the arm as picked collides depends on the sampled pick and place goals, which
    any change to the IK's arithmetic reshuffles, so the first seed (of eight) whose
    carried arm collides is the one checked; most of them do."""
    import shutil

    from smmp.locate import find_problem

    shutil.copytree(find_problem("rigid_pick_place"), tmp_path / "tall")
    scene = tmp_path / "tall" / "scene.toml"
    text = scene.read_text()
    text = text.replace('size = [0.6, 0.6, 0.6]\nxyz = [1.2, 1.0, 0.3]', 'size = [0.6, 0.6, 0.8]\nxyz = [1.2, 1.0, 0.4]')
    text = text.replace("xyz = [1.2, 1.0, 0.66]", "xyz = [1.2, 1.0, 0.86]")
    assert "0.86" in text and "0.8]" in text
    scene.write_text(text)
    for seed in range(8):
        result = plan(tmp_path / "tall", registry, "bl2", seed=seed)
        assert result.success, result.failure_reason
        if "carry_arm_optimisation" in result.steps[1].info["backend"]:
            break
    else:
        pytest.fail("from none of eight seeds did the arm as picked collide on the way")
    optimised = result.steps[1].info["backend"]["carry_arm_optimisation"]
    assert optimised["colliding_segments"] > 0 and optimised["collision_free"]
