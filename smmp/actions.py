"""From a symbolic action in a world to a motion problem in the A-Space.

``pick-akr(o, grasp)``: the robot-only AKR drives the end effector to the grasp pose; the
object is an obstacle except where the fingers close on it. ``place-akr(o, goal)``: the
AKR extended with the held object (inverted at the grasped link) drives the object to
its goal state under the chain constraint. ``apply_action`` advances the world to the
end of a trajectory.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from smmp import angles
from smmp.errors import SmmpError
from smmp.kinematics import se3
from smmp.kinematics.akr import GraspedObject, build_robot_akr
from smmp.ik import into_limits
from smmp.kinematics.collision import close_pairs
from smmp.kinematics.fk import forward_kinematics
from smmp.binding import Action
from smmp.motion import JointGoal, MotionProblem, PoseGoal, SceneContext, TaskGoal
from smmp.world import Held, Release, WorldState, footprint_obstacles, half_extents, object_link_poses, static_geometry

GRASP_TOLERANCE = 0.01  # m, end effector at the grasp pose
GRASP_ANGLE_TOLERANCE = 0.05  # rad
BASE_WEIGHTS = (2.0, 2.0, 0.5)  # key-configuration travel weights of x, y, yaw (docs/reference-setup.md)
#: travel weights by virtual base joint: x, y, yaw as the reference; a floating base's
#: height like x and y, its roll and pitch like yaw (ours)
BASE_JOINT_WEIGHTS = {"base_x": BASE_WEIGHTS[0], "base_y": BASE_WEIGHTS[1], "base_yaw": BASE_WEIGHTS[2],
                      "base_z": BASE_WEIGHTS[0], "base_roll": BASE_WEIGHTS[2], "base_pitch": BASE_WEIGHTS[2]}
ARM_WEIGHTS = (5.0, 1.0, 1.0, 1.0, 1.0, 1.0)
SEED_REACH = (0.3, 1.0)  # m: IK base seeds in this annulus around the target
GRID_RESOLUTION = 0.15
GRID_CLEARANCE = 0.05  # m added to the base's half width for the occupancy grid


@dataclass(frozen=True)
class PlanningSettings:
    """How the orchestrator plans every action, the same for every method."""

    safety_distance: float = 0.03
    time_budget: float = 30.0  # per action, seconds
    contact_margin: float = 0.05  # object links this close to an obstacle at the start are exempt from it
    goal_tries: int = 2  # goal configurations tried per visit of an action, best first (paper: retries per action)
    # times per plan a failed action may send the previous one to its next goal, or None: as
    # often as the plan's time budget allows. A count stopped plans with budget left that
    # would have succeeded (mirrored door_corridor: 3/10 with 2, 7/10 with 8, 9/10 bounded
    # by the budget only; docs/benchmarks.md); a protocol that fixes it sets it (the
    # ablation preset: 2), and so do tests that must end before the clock does
    backtracks: int | None = None


def _ee_rigid_group(tree, ee_link: str) -> list[str]:
    """The end-effector link and every link rigidly fixed to it (the gripper body)."""
    group = [ee_link]
    j = tree.parent_joint(ee_link)
    while j is not None and j.type == "fixed":
        group.append(j.parent)
        j = tree.parent_joint(j.parent)
    return group


def grid_band(robot) -> tuple[float, float]:
    """(lowest top, highest bottom): an obstacle is in the base's way on the floor plan
    when its top is above the first and its bottom below the second. A planar base meets
    whatever reaches below its body's top. A floating base flies over an obstacle whose
    top is below its body's bottom at the highest it may fly, and under one whose bottom is
    above its body's top at the lowest (``base_z`` limits: the flight envelope)."""
    ext = [(g.origin[2, 3] - h, g.origin[2, 3] + h) for g in robot.tree.links[robot.tree.root].geometries
           for h in [float((np.abs(g.origin[:3, :3]) @ half_extents(g.shape))[2])]]
    bottom, top = (min(e[0] for e in ext), max(e[1] for e in ext)) if ext else (0.0, 0.0)
    if robot.base != "floating":
        return -np.inf, robot.base_height + top
    z_lo, z_hi = robot.base_limits.get("base_z", (0.0, 0.0))
    return robot.base_height + z_hi + bottom, robot.base_height + z_lo + top


def base_grid(problem, footprint: "BaseFootprint"):
    """The occupancy grid of the base among the obstacle footprints of ``footprint``
    (:func:`base_footprint`), obstacles inflated by the base's half width plus a clearance.

    Built once per content: the worlds a look-ahead visits differ in where the robot and
    the object it holds are, rarely in the footprints (a drawer's eight branches share one
    grid), and a grid costs a few milliseconds of predicate over every cell."""
    arena = problem.scene.arena
    return _grid(footprint.obstacles, min(problem.robot.footprint) + GRID_CLEARANCE,
                 (float(arena.x[0]), float(arena.y[0])), (float(arena.x[1]), float(arena.y[1])))


@functools.lru_cache(maxsize=64)
def _grid(obstacles: tuple, radius: float, lower: tuple[float, float], upper: tuple[float, float]):
    """:func:`base_grid` by value (its connected components, computed on demand, are kept with it)."""
    from smmp.basegrid import OccupancyGrid, blocked_predicate

    grid = OccupancyGrid.from_predicate(lower, upper, blocked_predicate(obstacles, footprint=radius), GRID_RESOLUTION)
    grid.blocked.setflags(write=False)  # shared by every problem of this content
    return grid


def base_footprint(problem, static) -> "BaseFootprint":
    """The base's own box footprint among every obstacle footprint (2-D, exact at any yaw)."""
    from smmp.basegrid import BaseFootprint

    lowest_top, highest_bottom = grid_band(problem.robot)
    return BaseFootprint(tuple(footprint_obstacles(static, highest_bottom, lowest_top)), tuple(problem.robot.footprint))


def _robot_values(akr, q) -> dict[str, float]:
    names = akr.compiled.joint_names
    idx = list(akr.base_dofs) + list(akr.arm_dofs)
    return {names[i]: float(q[i]) for i in idx}


@dataclass(frozen=True, eq=False)
class ActionProblem:
    """One action in one world: its motion problem plus what goal selection needs to know
    about it. Built once by :func:`build_action_problem`, never changed."""

    action: Action
    problem: MotionProblem
    target_xy: np.ndarray
    fixed: dict[int, float]
    weights: np.ndarray
    seed_reach: tuple[float, float] = SEED_REACH  # IK base seeds in this annulus around target_xy
    carried_base: tuple[float, float, float] | None = None  # base pose moved rigidly with the grasped link
    # where goal selection measures travel from and seeds the arm around: for an empty
    # hand's approach (a pick without a tool), the start with the arm tucked (the arm pose
    # the last action left says nothing about the next object; the A* warm start folds the
    # arm while the base drives), else None (the start)
    reference: np.ndarray | None = None

    def carried_configuration(self) -> np.ndarray | None:
        """The start with the base moved rigidly with the grasped link (``carried_base``)
        and the object at its goal joints, the arm as it is: a goal configuration (the
        chain holds by construction) where the base can follow the object, as from a
        drawer pulled out or a door pulled open; None when the action carries no base along
        or that pose is outside the joint limits or within the safety distance of anything
        (a door pushed through its frame swings the carried base into the wall: repaired
        by IK it would be an arbitrary goal, not the continuation)."""
        if self.carried_base is None:
            return None
        mp = self.problem
        akr, q = mp.akr, mp.q_start.copy()
        for name, value in zip(("base_x", "base_y", "base_yaw"), self.carried_base):
            k = akr.base_dof(name)
            if k is not None:
                q[k] = value
        for k, value in self.fixed.items():
            q[k] = value
        turned = into_limits(akr, q)  # the heading into this action's window; the rest clipped
        moved = turned - q
        yaw = akr.base_dof("base_yaw")
        if yaw is not None:
            moved[yaw] = angles.turn(moved[yaw])  # a whole turn is no move
        if np.max(np.abs(moved)) > 1e-9:
            return None
        close = close_pairs(akr.compiled, turned, mp.safety_distance)
        return None if set(close.pair_ids.tolist()) - set(mp.resting_pairs) else turned


def heading_window(robot, world: WorldState):
    """The robot with its yaw limits a full turn centred on the heading it starts the action
    with: any heading is then at most half a turn away, as for a base that turns freely.
    (With fixed limits of ±π, a base facing west had to turn all the way round to face a
    little further, after a previous action left it at π.) A robot whose yaw really is
    limited keeps its limits."""
    from dataclasses import replace

    lo, hi = robot.base_limits.get("base_yaw", (-np.pi, np.pi))
    if hi - lo < 2 * np.pi - 1e-9:
        return robot
    yaw = float(world.robot.get("base_yaw", 0.0))
    return replace(robot, base_limits={**robot.base_limits, "base_yaw": (yaw - np.pi, yaw + np.pi)})


def tool_link(tool: str, link: str) -> str:
    """The name of a held tool's ``link`` in the robot's tree while the robot holds it."""
    return f"{tool}.{link}"


def robot_holding(problem, world: WorldState):
    """The robot with the tool in its gripper as part of its body: the tool's links (named
    :func:`tool_link`) fixed to the end effector where the grasp left them, geometry and
    all, so the tool collides like an arm link (and its tip can be an AKR's end link)."""
    from dataclasses import replace

    from smmp.kinematics.tree import Joint, KinematicTree, Link

    robot, held = problem.robot, world.held
    tool = problem.object(held.object)
    tree = KinematicTree(robot.tree.name, robot.tree.root, dict(robot.tree.links), dict(robot.tree.joints))
    poses = forward_kinematics(tool.tree, world.object_joints[held.object])
    to_grasped = se3.inv(poses[held.link])
    for name, link in tool.tree.links.items():
        new = tool_link(held.object, name)
        if new in tree.links:
            raise SmmpError(f"{problem.scene_file}: objects.{held.object}: link '{new}' clashes with a robot link")
        tree.add_link(Link(new, list(link.geometries)))
        tree.add_joint(Joint(f"{new}_fixed", "fixed", robot.ee_link, new, held.attach @ to_grasped @ poses[name]))
    return replace(robot, tree=tree)


def _tool_reach(problem, world: WorldState) -> float:
    """How far the held tool's tip is from the end effector (m)."""
    held = world.held
    tool = problem.object(held.object)
    poses = forward_kinematics(tool.tree, world.object_joints[held.object])
    return float(np.linalg.norm((held.attach @ se3.inv(poses[held.link]) @ poses[tool.tip])[:3, 3]))


def build_action_problem(problem, world: WorldState, action: Action, settings: PlanningSettings) -> ActionProblem:
    """The motion problem of ``action`` in ``world``. A tool in the gripper is part of the
    robot (:func:`robot_holding`) in every action but its own ``place-akr``; a tool grasp
    (``Grasp.tool``) attaches the tool's tip instead of the gripper."""
    robot = problem.robot
    obj = problem.object(action.object)
    seed_reach = SEED_REACH
    carried, resting = None, ()
    if action.verb == "pick-akr":
        grasp = obj.grasps[action.param]
        ee, body, carried_links = robot.ee_link, heading_window(robot, world), []
        if grasp.tool is None:
            if world.held is not None:
                raise SmmpError(f"{action}: the gripper already holds {world.held.object!r}")
            touching = _ee_rigid_group(robot.tree, robot.ee_link)
        else:
            if world.held is None or world.held.object != grasp.tool:
                raise SmmpError(f"{action}: grasp {grasp.name!r} is made with the tip of {grasp.tool!r}: "
                                "the gripper must hold it first (pick-akr)")
            if world.held_by_tip is not None:
                raise SmmpError(f"{action}: the tip of {grasp.tool!r} already holds {world.held_by_tip.object!r}")
            body = heading_window(robot_holding(problem, world), world)
            ee = tool_link(grasp.tool, problem.object(grasp.tool).tip)
            touching = [ee]
            carried_links = [tool_link(grasp.tool, n) for n in problem.object(grasp.tool).tree.links]
            seed_reach = (SEED_REACH[0], SEED_REACH[1] + _tool_reach(problem, world))
        # the object is an obstacle, except where the gripper (or the tool tip) touches it
        static = static_geometry(problem, world, exclude=world.carried())
        statics_of_link = [n for n, _, _ in static if n.startswith(f"{action.object}/{grasp.link}/")]
        disabled = [(g, s) for g in touching for s in statics_of_link] + _release_exempt(problem, world, body, static)
        akr, q_start = _exempt_resting_contacts(body, None, static, disabled, world.robot, carried_links,
                                                settings.contact_margin)
        T_goal = object_link_poses(problem, world, action.object)[grasp.link] @ grasp.pose
        goal: TaskGoal = PoseGoal(ee, T_goal, GRASP_TOLERANCE, GRASP_ANGLE_TOLERANCE)
        target_xy = T_goal[:2, 3]
        fixed: dict[int, float] = {}
    else:
        by_tip = world.held_by_tip is not None and world.held_by_tip.object == action.object
        held = world.held_by_tip if by_tip else world.held
        if held is None or held.object != action.object:
            raise SmmpError(f"{action}: the gripper must hold {action.object!r} first (pick-akr)")
        if not by_tip and world.held_by_tip is not None:
            raise SmmpError(f"{action}: the tip of {action.object!r} still holds {world.held_by_tip.object!r}")
        g = obj.goals[action.param]
        static = static_geometry(problem, world, exclude=world.carried())
        body = heading_window(robot_holding(problem, world) if by_tip else robot, world)
        attachment = GraspedObject(
            tree=obj.tree, root_pose=world.object_poses[action.object], joint_values=world.object_joints[action.object],
            grasped_link=held.link, attachment=held.attach, root_constraint=obj.root_held_by(held.grasp))
        carried_links = list(obj.tree.links)
        if by_tip:
            carried_links += [tool_link(world.held.object, n) for n in problem.object(world.held.object).tree.links]
            seed_reach = (SEED_REACH[0], SEED_REACH[1] + _tool_reach(problem, world))
        disabled = _goal_contacts(obj, world, g, static, settings.contact_margin) + _release_exempt(
            problem, world, body, static)
        akr, q_start = _exempt_resting_contacts(body, attachment, static, disabled,
                                                {**world.robot, **world.object_joints[action.object]},
                                                carried_links, settings.contact_margin)
        names = akr.compiled.joint_names
        if g.kind == "joints":
            goal = JointGoal(tuple(g.joints), tuple(g.joints.values()), g.tolerance)
            fixed = {names.index(j): v for j, v in g.joints.items()}
            target_xy = _grasped_at(problem, world, action.object, held.link, g.joints)
            carried = _carried_base(problem, world, action.object, held.link, g.joints)
        else:
            goal = PoseGoal(g.link, g.pose, g.tolerance, g.angle_tolerance, g.position_only)
            if g.support:
                near = _support_near_goal(obj, world, g, static, settings.safety_distance)
                resting = support_pairs(akr.compiled, attachment.tree.links, g.support, near)
            fixed = {}
            target_xy = g.pose[:2, 3]
            # a tool's goal link is away from the hand: seed the base that much further out
            poses = object_link_poses(problem, world, action.object)
            extra = float(np.linalg.norm(poses[g.link][:2, 3] - poses[held.link][:2, 3]))
            seed_reach = (seed_reach[0], seed_reach[1] + extra)
    resting = tuple(sorted(set(resting) | set(_release_pairs(problem, world, akr, q_start, settings.safety_distance))))
    weights = np.zeros(akr.compiled.nq)
    weights[list(akr.base_dofs)] = [BASE_JOINT_WEIGHTS[n] for n in akr.base_joint_names]
    weights[list(akr.arm_dofs)] = np.resize(ARM_WEIGHTS, len(akr.arm_dofs))
    footprint = base_footprint(problem, static)
    scene = SceneContext(grid=base_grid(problem, footprint), footprint=footprint, base_region=base_region(obj, action))
    arm_home = tuple(float(robot.home[n]) for n in akr.arm_joint_names) if set(akr.arm_joint_names) <= set(robot.home) else ()
    mp = MotionProblem(action=str(action), akr=akr, q_start=q_start, goal=goal,
                       safety_distance=settings.safety_distance, scene=scene, resting_pairs=resting, arm_home=arm_home)
    reference = None
    if action.verb == "pick-akr" and obj.grasps[action.param].tool is None and arm_home:
        reference = q_start.copy()
        reference[list(akr.arm_dofs)] = arm_home
    return ActionProblem(action, mp, np.asarray(target_xy, dtype=float), fixed, weights,
                         seed_reach, carried, reference)


def base_region(obj, action: Action):
    """The baselines' base-pose region of an action (docs/problem-format.md): ``reach`` for
    pick-akr; for place-akr the region whose ``goal`` is the action's goal, else ``final``."""
    if action.verb == "pick-akr":
        return obj.regions.get("reach")
    for r in obj.regions.values():
        if r.goal == action.param:
            return r
    return obj.regions.get("final")


def _carried_base(problem, world, name, link, joints) -> tuple[float, float, float]:
    """Where the base would be if it moved rigidly with the grasped link from its current
    pose to its pose at the goal joint values: the chain holds there (an IK seed)."""
    w = world.copy()
    now = object_link_poses(problem, w, name)[link]
    w.object_joints[name].update(joints)
    delta = object_link_poses(problem, w, name)[link] @ se3.inv(now)
    base = problem.robot.base_pose({k: world.robot[k] for k in problem.robot.base_joints if k in world.robot})
    moved = delta @ base
    yaw = float(np.arctan2(moved[1, 0], moved[0, 0]))
    return float(moved[0, 3]), float(moved[1, 3]), yaw


def _grasped_at(problem, world, name, link, joints) -> np.ndarray:
    w = world.copy()
    w.object_joints[name].update(joints)
    return object_link_poses(problem, w, name)[link][:2, 3]


def support_pairs(compiled, object_links, support: str, near=None) -> tuple[int, ...]:
    """Pairs of the placed object's links and the geometry of its ``support`` (an obstacle,
    or an object whose geometries are named ``support/link/index``): resting contact. With
    ``near`` (static names), only the support's geometries among them."""
    links = set(object_links)

    def of_support(name: str) -> bool:
        return (name == support or name.startswith(f"{support}/")) and (near is None or name in near)

    return tuple(k for k, (a, b) in enumerate(compiled.pair_names)
                 if (a in links and of_support(b)) or (b in links and of_support(a)))


def _exempt_resting_contacts(robot, attachment, static, disabled, values, carried_links, margin):
    """The AKR and its start configuration (from joint ``values`` by name), rebuilt without
    pairs of the carried links (object, held tool) and obstacles already within ``margin``
    at the start — a door in its frame, a drawer in its cabinet, a stick on its stand: the
    allowed-collision rule."""
    disabled = list(disabled)
    akr = build_robot_akr(robot, obj=attachment, static=static, disabled_pairs=disabled)
    q_start = akr.named_q(values)
    if not carried_links:
        return akr, q_start
    close = close_pairs(akr.compiled, q_start, margin).pair_ids
    exempt = [akr.compiled.pair_names[k] for k in close[akr.compiled.static_pair_mask(carried_links)[close]]]
    if not exempt:
        return akr, q_start
    return build_robot_akr(robot, obj=attachment, static=static, disabled_pairs=disabled + exempt), q_start


def _goal_contacts(obj, world: WorldState, goal, static, margin: float) -> list[tuple[str, str]]:
    """Pairs of the object's links and obstacles within ``margin`` at a joint goal, the
    object alone at its goal joint values: a closed door or drawer rests in its frame as it
    did at the start of an opening (the allowed-collision rule at the other end)."""
    from smmp.kinematics.collision import pair_distances
    from smmp.kinematics.compile import compile_tree

    if goal.kind != "joints" or not static or not any(link.geometries for link in obj.tree.links.values()):
        return []
    c = compile_tree(obj.tree, world.object_poses[obj.name], static=static, self_collision=False)
    values = {**world.object_joints[obj.name], **goal.joints}
    res = pair_distances(c, np.array([values.get(n, 0.0) for n in c.joint_names], dtype=float))
    return [c.pair_names[int(k)] for k, d in zip(res.pair_ids, res.distance) if d < margin]


def _support_near_goal(obj, world: WorldState, goal, static, distance: float) -> set[str]:
    """The support's geometries within ``distance`` of the object placed at its pose goal
    (a position goal keeps the link's current orientation): what it rests on — the
    drawer's floor, not the drawer's walls."""
    from smmp.kinematics.compile import shape_distance

    mine = [s for s in static if s[0] == goal.support or s[0].startswith(f"{goal.support}/")]
    local = forward_kinematics(obj.tree, world.object_joints[obj.name])
    T_link = goal.pose.copy()
    if goal.position_only:  # where the link points now (world pose = root pose @ local)
        T_link[:3, :3] = (world.object_poses[obj.name] @ local[goal.link])[:3, :3]
    root = T_link @ se3.inv(local[goal.link])
    placed = [(g.shape, root @ local[name] @ g.origin) for name, link in obj.tree.links.items()
              for g in link.geometries]
    return {n for n, shape, pose in mine if any(shape_distance(a, T, shape, pose) < distance for a, T in placed)}


def _released_hand(problem, world: WorldState) -> tuple[set[str], str, str]:
    """(hand links, released object, released link) of the last place's release, or empty."""
    r = world.released
    if r is None:
        return set(), "", ""
    if r.tool is None:
        return set(_ee_rigid_group(problem.robot.tree, problem.robot.ee_link)), r.object, r.link
    return {tool_link(r.tool, problem.object(r.tool).tip)}, r.object, r.link


def _release_exempt(problem, world: WorldState, body, static) -> list[tuple[str, str]]:
    """The hand (or the held tool's tip) against the link the last place let go of: the
    next motion starts at it, as a pick ends at its grasp (the allowed-collision rule of the
    retreat; the rest of that object: :func:`_release_pairs`)."""
    hand, name, link = _released_hand(problem, world)
    statics = [n for n, _, _ in static if n.startswith(f"{name}/{link}/")]
    return [(h, s) for h in hand if h in body.tree.links for s in statics]


def _release_pairs(problem, world: WorldState, akr, q_start, safety: float) -> tuple[int, ...]:
    """Pairs of the hand and the rest of the object the last place let go of (a door's
    panel beside its handle) that start closer than the safety distance: during the next
    action they keep none (contact pairs, like resting contact) but may not collide."""
    from smmp.kinematics.collision import pair_distances

    hand, name, _ = _released_hand(problem, world)
    mine = f"{name}/"
    ids = [k for k, (a, b) in enumerate(akr.compiled.pair_names)
           if hand and ((a in hand and b.startswith(mine)) or (b in hand and a.startswith(mine)))]
    if not ids:
        return ()
    res = pair_distances(akr.compiled, q_start, ids)
    return tuple(int(k) for k, d in zip(res.pair_ids, res.distance) if d < safety)


RIDING_DISTANCE = 0.005  # m: a free object this close to a part of an articulated object rides on it


def _move_riders(problem, before: WorldState, after: WorldState, name: str) -> None:
    """Free (floating-root) objects resting on a part of ``name`` that the action moved go
    with that part: a box in a drawer comes out with the drawer. Resting: within
    ``RIDING_DISTANCE`` of the part's geometry before the action."""
    from smmp.kinematics.compile import shape_distance

    obj = problem.object(name)
    if obj.root != "fixed" or not obj.tree.moving_joints():
        return
    old, new = object_link_poses(problem, before, name), object_link_poses(problem, after, name)
    moved = [n for n in obj.tree.links if obj.tree.links[n].geometries and not np.allclose(old[n], new[n])]
    for other, o in problem.scene.objects.items():
        if other == name or o.root != "floating" or other in before.carried():
            continue
        mine = object_link_poses(problem, before, other)
        parts = [(g.shape, mine[n] @ g.origin) for n, link in o.tree.links.items() for g in link.geometries]
        for link in moved:
            if any(shape_distance(a, Ta, g.shape, old[link] @ g.origin) <= RIDING_DISTANCE
                   for a, Ta in parts for g in obj.tree.links[link].geometries):
                after.object_poses[other] = new[link] @ se3.inv(old[link]) @ before.object_poses[other]
                break


def apply_action(problem, world: WorldState, ap: ActionProblem, q_final: np.ndarray) -> WorldState:
    """The world at the end of ``ap``'s trajectory, ending at ``q_final``: a pick attaches
    the object to the gripper (or the held tool's tip), a place leaves it in its goal state
    and detaches it, and an object still carried follows the hand."""
    akr = ap.problem.akr
    w = world.with_robot(_robot_values(akr, q_final))
    if "base_yaw" in w.robot:  # the same heading, written in (−π, π] (each action's limits centre on it)
        w.robot["base_yaw"] = angles.wrap(w.robot["base_yaw"])
    action = ap.action
    T_ee = akr.compiled.link_pose(q_final, problem.robot.ee_link)
    w.released = None
    if action.verb == "pick-akr":
        grasp = problem.object(action.object).grasps[action.param]
        T_link = object_link_poses(problem, w, action.object)[grasp.link]
        held = Held(action.object, action.param, grasp.link, se3.inv(T_ee) @ T_link)
        if grasp.tool is None:
            w.held = held
        else:
            w.held_by_tip = held
    else:
        obj = problem.object(action.object)
        w.object_joints[action.object].update(akr.object_values(q_final))
        if akr.constraint != "fixed":  # a fixed root stays exactly where it is (no chain drift)
            w.object_poses[action.object] = akr.compiled.link_pose(q_final, obj.tree.root)
        _move_riders(problem, world, w, action.object)
        if w.held_by_tip is not None and w.held_by_tip.object == action.object:
            w.released = Release(action.object, w.held_by_tip.link, w.held.object)
            w.held_by_tip = None
        else:
            w.released = Release(action.object, w.held.link)
            w.held = None
    if w.held is not None and problem.object(w.held.object).root_held_by(w.held.grasp) == "floating":
        h = w.held  # carried along: its root where the hand has taken it
        poses = forward_kinematics(problem.object(h.object).tree, w.object_joints[h.object])
        w.object_poses[h.object] = T_ee @ h.attach @ se3.inv(poses[h.link]) @ poses[problem.object(h.object).tree.root]
    return w
