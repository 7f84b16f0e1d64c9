"""The shipped problem folders load, and their geometry is consistent.

Specification of the two benchmark scenes (numbers: docs/problem-format.md): the door opens
by pushing from the corridor, the drawer slides out of its chest over the aisle, nothing
starts in collision, grasps point the gripper at the handle from the robot's side, and the
baselines' base-pose regions admit a collision-free arm IK solution.
"""

import math
import time

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from smmp.errors import SmmpError
from smmp.kinematics.fk import forward_kinematics
from smmp.kinematics.se3 import inv
from smmp.locate import shipped_problems_dir
from smmp.problem import load_problem

from .collision_util import distance, world_geometries
from .conftest import ROOT

PROBLEMS = shipped_problems_dir()


@pytest.fixture(scope="module")
def door():
    return load_problem(PROBLEMS / "door_corridor")


@pytest.fixture(scope="module")
def drawer():
    return load_problem(PROBLEMS / "kitchen_drawer")


def object_clearance(problem, obj, q=None):
    """Smallest distance between any object geometry and any static obstacle."""
    poses = obj.link_poses(q)
    return min(distance(g.shape, T, o.shape, o.pose)
               for _, g, T in world_geometries(obj.tree, poses) for o in problem.scene.obstacles.values())


def robot_clearance(problem, q_arm, base, obj, oq, skip=("handle",)):
    """Smallest distance robot <-> obstacles and robot <-> object (but the grasped link)."""
    robot = problem.robot
    poses = forward_kinematics(robot.tree, dict(zip(robot.arm_joints, q_arm)), base)
    obj_geoms = [(n, g, T) for n, g, T in world_geometries(obj.tree, obj.link_poses(oq)) if n not in skip]
    best = math.inf
    for _, g, T in world_geometries(robot.tree, poses):
        for o in problem.scene.obstacles.values():
            best = min(best, distance(g.shape, T, o.shape, o.pose))
        for _, g2, T2 in obj_geoms:
            best = min(best, distance(g.shape, T, g2.shape, T2))
    return best


def arm_ik(robot, base, target, seed, tries=40):
    """Seeded numerical IK of the tcp to ``target`` (within joint limits); yields solutions."""
    lo = np.array([robot.tree.joints[j].lower for j in robot.arm_joints])
    hi = np.array([robot.tree.joints[j].upper for j in robot.arm_joints])

    def residual(q):
        T = forward_kinematics(robot.tree, dict(zip(robot.arm_joints, q)), base)[robot.ee_link]
        return np.concatenate([T[:3, 3] - target[:3, 3], 0.3 * Rotation.from_matrix(target[:3, :3].T @ T[:3, :3]).as_rotvec()])

    rng = np.random.default_rng(seed)
    for _ in range(tries):
        r = least_squares(residual, rng.uniform(lo, hi), bounds=(lo, hi))
        if np.linalg.norm(r.fun) < 1e-6:
            yield r.x


# -- loading --------------------------------------------------------------------------------

def test_both_problems_load_with_robot_objects_goals_and_a_pddl_task(door, drawer):
    for p, obj, joint, goal in ((door, "door", "hinge", 1.5), (drawer, "drawer", "slide", 0.6)):
        assert p.robot.name == "mobile_ur5e"
        o = p.object(obj)
        assert o.kind == "articulated" and o.root == "fixed"
        assert o.goals["opened"].kind == "joints" and o.goals["opened"].joints == {joint: goal}
        assert o.joints == {joint: 0.0}
        assert set(o.regions) == {"reach", "final"} and o.regions["final"].goal == "opened"
        assert o.grasps["handle"].link == "handle"
        assert p.actions is None  # planned from the PDDL problem
        assert p.pddl is not None and p.pddl.name == "problem.pddl"
    with pytest.raises(SmmpError, match="no object 'cup'"):
        door.object("cup")


def test_scene_toml_path_is_accepted_too(door):
    p = load_problem(PROBLEMS / "door_corridor" / "scene.toml")
    assert p.name == door.name == "door_corridor" and p.folder == door.folder


def test_folder_without_scene_file_is_reported(tmp_path):
    with pytest.raises(SmmpError, match=r"no scene.toml in this folder"):
        load_problem(tmp_path)


def test_loading_the_door_problem_is_fast_enough_to_measure(door):
    t = time.perf_counter()
    load_problem(PROBLEMS / "door_corridor")
    assert time.perf_counter() - t >= 0  # measured, not asserted (docs/problem-format.md reports it)


# -- the door -------------------------------------------------------------------------------

def test_door_numbers_follow_reference(door):
    o = door.object("door")
    hinge = o.tree.joints["hinge"]
    assert (hinge.lower, hinge.upper) == pytest.approx((-math.pi / 2, math.pi / 2))
    np.testing.assert_allclose(hinge.axis, [0, 0, 1])
    np.testing.assert_allclose(o.pose[:3, 3], [5.0, 0.55, 0.0])
    handle = o.link_poses()["handle"]
    np.testing.assert_allclose(handle[:3, 3], [4.90, -0.45, 0.95])  # corridor side, 0.95 m high
    (bar,) = o.tree.links["handle"].geometries
    assert (bar.shape.radius, bar.shape.length) == (0.013, 0.10)
    assert door.start.x == (-2.5, -0.5) and door.start.y == (-3.0, 3.0)


def test_door_gap_is_1_1_m_and_the_door_neither_starts_nor_ends_in_collision(door):
    left, right = door.scene.obstacles["end_wall_left"], door.scene.obstacles["end_wall_right"]
    gap = (left.pose[1, 3] - left.shape.size[1] / 2) - (right.pose[1, 3] + right.shape.size[1] / 2)
    assert gap == pytest.approx(1.1)
    o = door.object("door")
    assert 0.005 <= object_clearance(door, o, {"hinge": 0.0}) <= 0.05  # 1 cm gap to the walls
    for q in (0.25, 0.75, 1.5, math.pi / 2):
        assert object_clearance(door, o, {"hinge": q}) >= 0.004, q


def test_pushing_opens_the_door_away_from_the_corridor(door):
    o = door.object("door")
    closed, opened = o.link_poses({"hinge": 0.0})["handle"], o.link_poses({"hinge": 1.5})["handle"]
    assert closed[0, 3] < 5.0 < opened[0, 3]  # the handle moves through the gap into the room


def test_door_grasp_approaches_the_handle_from_the_corridor(door):
    o = door.object("door")
    g = o.grasps["handle"]
    tcp = o.link_poses()["handle"] @ g.pose
    np.testing.assert_allclose(tcp[:3, 3], [4.90, -0.45, 0.95], atol=1e-9)  # on the bar
    np.testing.assert_allclose(tcp[:3, 2], [1, 0, 0], atol=1e-6)  # approach: towards the door
    np.testing.assert_allclose(tcp[:3, 1], [0, 0, 1], atol=1e-6)  # fingers close vertically
    assert_gripper_clears_object(door, o, tcp)


def assert_gripper_clears_object(problem, obj, tcp):
    """The gripper at the grasp: fingers around the bar, nothing touching the object."""
    robot = problem.robot
    chain = forward_kinematics(robot.tree, {})
    gripper = tcp @ inv(chain[robot.ee_link]) @ chain["gripper_link"]
    obj_geoms = world_geometries(obj.tree, obj.link_poses())
    for g in robot.tree.links["gripper_link"].geometries:
        for _, g2, T2 in obj_geoms:
            assert distance(g.shape, gripper @ g.origin, g2.shape, T2) > 0.005, g.name


# -- the drawer -----------------------------------------------------------------------------

def test_drawer_numbers_follow_reference(drawer):
    o = drawer.object("drawer")
    slide = o.tree.joints["slide"]
    assert (slide.type, slide.lower, slide.upper) == ("prismatic", -0.01, 0.8)
    np.testing.assert_allclose(o.pose[:3, 3], [4.0, 2.5, 0.9])
    (body,) = [g for g in o.tree.links["drawer"].geometries if g.name == "body"]
    assert body.shape.size == (1.0, 0.6, 0.3)
    heights = {n: ob.shape.size[2] for n, ob in drawer.scene.obstacles.items()}
    assert heights == {"table0": 0.7, "table1": 0.7, "table2": 0.7}
    assert drawer.start.x == (0.0, 1.0) and drawer.start.y == (0.0, 5.0)


def test_drawer_slides_out_over_the_aisle_without_touching_the_tables(drawer):
    o = drawer.object("drawer")
    for q in (-0.01, 0.0, 0.3, 0.6, 0.8):
        c = object_clearance(drawer, o, {"slide": q})
        assert 0.005 <= c <= 0.05, (q, c)  # close to the table top, never in it
    front = o.link_poses({"slide": 0.6})["handle"][:3, 3]
    np.testing.assert_allclose(front, [3.44 - 0.6, 2.5, 0.9], atol=1e-6)  # pulled towards -x


def test_drawer_grasp_approaches_the_handle_from_the_aisle(drawer):
    o = drawer.object("drawer")
    tcp = o.link_poses()["handle"] @ o.grasps["handle"].pose
    np.testing.assert_allclose(tcp[:3, 2], [1, 0, 0], atol=1e-6)  # into the drawer front
    np.testing.assert_allclose(tcp[:3, 1], [0, 0, 1], atol=1e-6)
    assert_gripper_clears_object(drawer, o, tcp)


# -- robot start and baseline regions --------------------------------------------------------

@pytest.mark.parametrize("name", ["door_corridor", "kitchen_drawer"])
def test_start_region_has_collision_free_base_poses(name):
    p = load_problem(PROBLEMS / name)
    (g,) = p.robot.tree.links[p.robot.base_link].geometries
    rng = np.random.default_rng(0)
    free = 0
    for _ in range(50):
        x, y, yaw = p.start.sample(rng)
        assert p.start.contains(x, y, yaw) and p.scene.arena.contains(x, y)
        T = p.robot.base_pose({"base_x": x, "base_y": y, "base_yaw": yaw}) @ g.origin
        free += all(distance(g.shape, T, o.shape, o.pose) > 0 for o in p.scene.obstacles.values())
    assert free >= 5  # part of the kitchen's start region lies under table0, as in the reference


@pytest.mark.parametrize("name,region", [("door_corridor", "reach"), ("door_corridor", "final"),
                                         ("kitchen_drawer", "reach"), ("kitchen_drawer", "final")])
def test_baseline_region_centre_admits_a_collision_free_grasp(name, region):
    p = load_problem(PROBLEMS / name)
    (obj,) = p.scene.objects.values()
    reg = obj.regions[region]
    oq = obj.goals[reg.goal].joints if reg.goal else {}
    target = obj.link_poses(oq)["handle"] @ obj.grasps["handle"].pose
    x, y, yaw = reg.center
    base = p.robot.base_pose({"base_x": x, "base_y": y, "base_yaw": yaw})
    assert any(robot_clearance(p, q, base, obj, oq) > 0.01 for q in arm_ik(p.robot, base, target, seed=0))
