"""Goal selection: the nearest-goal refiner and plan refinement with look-ahead (Alg. 2)."""

import json
from dataclasses import replace

import numpy as np
import pytest

from smmp.actions import PlanningSettings
from smmp.goals import goal_reached
from smmp.motion import Deadline
from smmp.orchestrator import action_request
from smmp.planner import Planner
from smmp.families import generate
from smmp.ik import into_limits
from smmp.refine import known_goals
from smmp.registry import default_registry
from smmp.actions import apply_action
from smmp_keyconfigs.nearest import NearestGoal
from smmp_keyconfigs.window import WindowRefiner, downsample, travel

from .conftest import run_cli


def test_downsample_keeps_members_nearest_the_centroids():
    rng = np.random.default_rng(0)
    # three tight clusters of base poses (x, y, yaw) + an arm joint
    centres = np.array([[0, 0, 0], [3, 0, 1], [0, 3, -1]], float)
    configs = [np.r_[c + rng.normal(0, 0.05, 3), rng.normal()] for c in centres for _ in range(10)]
    reps = downsample(configs, np.array([0, 1, 2]), 3, np.random.default_rng(1))
    assert len(reps) == 3
    assert all(any(r is c for c in configs) for r in reps)  # representatives are real samples
    got = sorted(tuple(np.round(r[:2])) for r in reps)
    assert got == sorted(tuple(c[:2]) for c in centres)
    again = downsample(configs, np.array([0, 1, 2]), 3, np.random.default_rng(1))
    assert all(np.array_equal(a, b) for a, b in zip(reps, again))


def test_small_sets_are_kept_whole():
    configs = [np.zeros(4), np.ones(4)]
    assert downsample(configs, np.array([0, 1, 2]), 5, np.random.default_rng(0)) == configs


@pytest.fixture(scope="module")
def door_request():
    planner = Planner("door_corridor")
    return planner.problem, planner.task_plan().actions, planner.initial_world((-1.0, 0.0, 0.0))




def make_request(door_request, seed=0):
    problem, actions, world = door_request
    return action_request(problem, actions, 0, world, seed, PlanningSettings(), Deadline(30.0))


@pytest.mark.parametrize("refiner", [NearestGoal(6, 300, 0.02, 0.10), WindowRefiner(1, 6, 4, 300, 0.02, 0.10)])
def test_refiners_return_a_valid_reachable_goal(door_request, refiner):
    ap, request = make_request(door_request)
    mp = ap.problem
    goals = refiner.select_goals(request).goals
    assert goals
    for q in goals:
        assert goal_reached(mp.akr, q, mp.goal)
        assert not mp.akr.compiled.in_collision(q, 0.02)
        assert mp.scene.grid.reachable(mp.q_start[:2], q[:2])


def test_look_ahead_builds_the_next_action_in_the_world_the_goal_leads_to(door_request):
    ap, request = make_request(door_request)
    q = NearestGoal(4, 300, 0.02, 0.10).select_goals(request).goals[0]
    nxt = request.next_request(q)
    assert nxt.problem.action == "place-akr(door, opened)"
    assert np.allclose(nxt.problem.q_start[:9], q)  # the place starts where the pick ended
    assert abs(nxt.problem.akr.chain_residual(nxt.problem.q_start)).max() < 1e-2
    assert nxt.next_request(nxt.problem.q_start) is None  # end of the plan


def test_window_refiner_is_deterministic_by_seed(door_request):
    ref = WindowRefiner(1, 6, 4, 300, 0.02, 0.10)
    a = ref.select_goals(make_request(door_request, seed=5)[1]).goals
    b = ref.select_goals(make_request(door_request, seed=5)[1]).goals
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))


def test_nearest_ranks_goals_by_weighted_travel(door_request):
    from smmp.ik import weighted_distance

    _, request = make_request(door_request)
    goals = NearestGoal(5, 300, 0.02, 0.0).select_goals(request).goals
    costs = [weighted_distance(request.problem.q_start, q, request.weights) for q in goals]
    assert costs == sorted(costs)


def test_travel_counts_base_and_arm_only(door_request):
    ap, request = make_request(door_request)
    q = request.problem.q_start
    moved = q.copy()
    moved[0] += 1.0  # base x by 1 m, weight 2 -> cost 4
    assert travel(request, q, request, moved) == pytest.approx(4.0)


def test_goal_sampling_says_why_it_found_nothing(door_request):
    """An unreachable goal (the handle 3 m up): every try is accounted for, by cause."""
    import dataclasses

    from smmp.ik import GoalSampling, sample_goal_configurations
    from smmp.refine import GoalRequest

    ap, request = make_request(door_request)
    goal = request.problem.goal
    pose = np.array(goal.pose)
    pose[2, 3] = 3.0
    high = dataclasses.replace(request.problem, goal=dataclasses.replace(goal, pose=pose))
    found, report = sample_goal_configurations(high.akr, high.goal, request.seeder, np.random.default_rng(0),
                                               max_solutions=2, max_tries=12)
    assert found == [] and report.tries == 12 and sum(report.causes.values()) == 12
    assert report.describe().startswith("12 tries, 0 goals: 12 did not converge")
    selection = NearestGoal(2, 12, 0.02, 0.0).select_goals(dataclasses.replace(request, problem=high))
    assert selection.goals == () and selection.why_none.startswith("12 tries, 0 goals")
    assert GoalSampling(10, 1, {"did not converge": 6, "collided with wall": 2, "collided with door": 1,
                                "base unreachable": 1}).describe() == (
        "10 tries, 1 goals: 6 did not converge, 3 collided (most with wall), 1 base unreachable")


def test_random_order_is_a_seeded_shuffle_of_the_same_key_configurations(door_request):
    """The ablation's l = 0: the valid goals the window refiner finds, in a random order
    fixed by the seed, and nothing looked ahead."""
    ranked = WindowRefiner(0, 6, 6, 900, 0.02, 0.0).select_goals(make_request(door_request, seed=3)[1])
    shuffled = [WindowRefiner(0, 6, 6, 900, 0.02, 0.0, order="random").select_goals(make_request(door_request, seed=3)[1])
                for _ in range(2)]
    key = lambda goals: sorted(tuple(np.round(q, 9)) for q in goals)
    assert len(ranked.goals) >= 2 and key(shuffled[0].goals) == key(ranked.goals)
    assert all(np.array_equal(a, b) for a, b in zip(shuffled[0].goals, shuffled[1].goals))
    assert shuffled[0].info["layers"] == 1


def test_look_ahead_hands_its_samples_of_the_next_action_on(door_request):
    """The window refiner's selection carries the valid goals it sampled for the next action;
    given them as ``known``, the next action's own layer samples nothing more (``reuse``).
    A window of 2: the opening's layer is then not the window's last, so it is sampled in
    every pick's world (the last layer skips worlds that cannot lead the best chain)."""
    ref = WindowRefiner(2, 6, 4, 300, 0.02, 0.10, reuse=True)
    problem, actions, world = door_request
    # a pick goal the base can follow the handle from (the door pulled open carries a configuration
    # along), in a world where every hint is a goal again (a hint from another branch's world can
    # fail here: the grasp differs within its tolerance, and a joint at its limit cannot follow)
    for seed in range(8):
        ap, request = make_request(door_request, seed=seed)
        selection = ref.select_goals(request)
        assert len(selection.next_goals) >= 6
        nexts = [action_request(problem, actions, 1, apply_action(problem, world, ap, q), seed, PlanningSettings(),
                                Deadline(30.0), known=selection.next_goals)[1] for q in selection.goals]
        nxt = next((r for r in nexts if r.carried() is not None
                    and len(known_goals(r, 0.02, 0.10)) >= len(selection.next_goals)), None)
        if nxt is not None:
            break
    assert nxt is not None
    assert nxt.known == selection.next_goals
    known = known_goals(nxt, 0.02, 0.10)
    assert len(known) >= len(selection.next_goals)
    second = ref.select_goals(nxt)
    assert second.info["known"] == len(known)
    assert second.info["sampling"].startswith("0 tries")
    assert all(goal_reached(nxt.problem.akr, q, nxt.problem.goal) for q in second.goals)
    # without reuse (the default) the hints are solved again too, but not the carried pose
    plain = WindowRefiner(2, 6, 4, 300, 0.02, 0.10)
    again = plain.select_goals(nxt)
    assert again.info["known"] == len(known_goals(nxt, 0.02, 0.10, carried=False)) == len(known) - 1


def test_by_default_the_goals_sampled_in_the_world_of_the_first_goal_are_handed_on(door_request):
    """Without ``reuse``, the selection hands on the next action's goals that the look-ahead
    sampled in the world of its first goal, the continuation the ranking was judged by,
    and the next action's layer starts from them, sampling only what is missing."""
    ref = WindowRefiner(1, 6, 4, 300, 0.02, 0.10)
    problem, actions, world = door_request
    ap, request = make_request(door_request, seed=1)
    selection = ref.select_goals(request)
    assert selection.next_goals and len(selection.next_goals) < 6
    world_of_first = apply_action(problem, world, ap, selection.goals[0])
    own = action_request(problem, actions, 1, world_of_first, 1, PlanningSettings(), Deadline(30.0))[1]
    redrawn = ref._pooled_layer(request, [selection.goals[0]])[2]  # the same world sampled again
    assert all(np.allclose(a, into_limits(own.problem.akr, b)) for a, b in zip(redrawn, selection.next_goals))
    nxt = replace(own, known=selection.next_goals)
    second = ref.select_goals(nxt)
    assert second.info["known"] == len(known_goals(nxt, 0.02, 0.10, carried=False)) >= 1


def asking(request):
    """``request`` with a ``next_request`` that records the configurations it is asked for."""
    asked = []

    def next_request(q):
        asked.append(np.array(q))
        return request.next_request(q)

    return replace(request, next_request=next_request), asked


def test_the_last_layer_skips_worlds_whose_chain_already_costs_more_than_the_best(door_request):
    """Branch and bound in the window's last layer: a world is not sampled once a complete
    chain costs no more than the chain ending at it; without a bound every world is."""
    ref = WindowRefiner(1, 6, 4, 300, 0.02, 0.10)
    ap, request = make_request(door_request, seed=1)
    first = ref._layer(request)[0]
    assert len(first) >= 3
    wrapped, asked = asking(request)
    ref._pooled_layer(wrapped, first, np.array([0.0] + [1e9] * (len(first) - 1)))
    assert len(asked) == 1 and np.array_equal(asked[0], first[0])
    ref._pooled_layer(wrapped, first, np.array([1e9] * (len(first) - 1) + [0.0]))
    assert len(asked) == 2 and np.array_equal(asked[1], first[-1])  # the cheapest first
    asked.clear()
    ref._pooled_layer(wrapped, first)
    assert len(asked) == len(first)


def test_the_worlds_a_selection_skips_cost_more_than_those_it_samples(door_request):
    """In a real selection, the sampled worlds are the cheapest to reach, and every skipped
    one costs more to reach than the goal chosen first."""
    ref = WindowRefiner(1, 8, 8, 300, 0.02, 0.10)
    skipped_any = False
    for seed in range(4):
        ap, request = make_request(door_request, seed=seed)
        wrapped, asked = asking(request)
        selection = ref.select_goals(wrapped)
        cost = {g.tobytes(): travel(request, request.origin, request, g) for g in selection.goals}
        sampled = [cost[q.tobytes()] for q in asked]
        skipped = sorted(set(cost.values()) - set(sampled))
        assert sampled == sorted(sampled)
        if skipped:
            skipped_any = True
            assert skipped[0] >= max(sampled) and skipped[0] >= cost[selection.goals[0].tobytes()]
    assert skipped_any


def test_known_goals_are_solved_again_in_the_world_at_hand(door_request):
    """Hints seed IK in this world: a valid one comes back as it was (its heading turned
    into the action's window), one a little off comes back on the goal, one of another
    model is dropped, and each must pass the tests a sampled goal passes (here: no base
    keeps 5 m from every obstacle)."""
    ap, request = make_request(door_request, seed=4)
    mp = ap.problem
    good = NearestGoal(4, 300, 0.02, 0.10).select_goals(request).goals[0]
    turned = good.copy()
    turned[2] += 2 * np.pi  # the same heading a whole turn round
    off_goal = good.copy()
    off_goal[3] += 0.05  # the shoulder turned: the hand leaves the handle
    assert not goal_reached(mp.akr, off_goal, mp.goal)
    hinted = replace(request, known=(turned, off_goal, good[:-1]))
    kept = known_goals(hinted, 0.02, 0.10)
    assert len(kept) == 2 and np.allclose(kept[0], good)
    assert goal_reached(mp.akr, kept[1], mp.goal) and not mp.akr.compiled.in_collision(kept[1], 0.02)
    assert known_goals(hinted, 0.02, 5.0) == []


def test_the_configuration_carried_along_with_the_door_holds_the_handle_at_the_goal(door_request):
    """The base moved rigidly with the handle from the pick to the opened door, the arm as
    it was: the chain closes there with the hinge at its goal (a hint for goal selection)."""
    ap, request = make_request(door_request, seed=1)
    problem, actions, world = door_request
    goals = NearestGoal(4, 300, 0.02, 0.10).select_goals(request).goals
    pulls = [(q, action_request(problem, actions, 1, apply_action(problem, world, ap, q), 1, PlanningSettings(),
                                Deadline(30.0))[0]) for q in goals]
    q, push = next((q, push) for q, push in pulls if push.carried_configuration() is not None)
    carried = push.carried_configuration()
    akr = push.problem.akr
    assert np.abs(akr.chain_residual(carried)).max() < 1e-9
    assert goal_reached(akr, carried, push.problem.goal)
    assert np.allclose(carried[list(akr.arm_dofs)], q[3:9])
    assert ap.carried_configuration() is None  # a pick carries nothing along


def test_a_door_pushed_through_its_frame_carries_a_configuration_along_only_where_it_is_clear(tmp_path):
    """Pushing a door open carries the base rigidly through the frame: where that pose ends
    in the wall, or within the safety distance of anything, there is no hint (an IK repair of
    it would be an arbitrary goal, not the continuation); where it ends clear, it is one."""
    folder = generate(default_registry().family("door"), 12, tmp_path / "door-seed-12").folder
    planner = Planner(folder)
    assert "push" in planner.problem.description.lower()
    problem, actions, world = planner.problem, planner.task_plan().actions, planner.initial_world(seed=0)
    ap, request = action_request(problem, actions, 0, world, 0, PlanningSettings(), Deadline(30.0))
    for q in NearestGoal(3, 300, 0.02, 0.10).select_goals(request).goals:
        push, _ = action_request(problem, actions, 1, apply_action(problem, world, ap, q), 0, PlanningSettings(),
                                 Deadline(30.0))
        assert push.carried_base is not None
        mp = push.problem
        carried = push.carried_configuration()
        if carried is not None:
            assert goal_reached(mp.akr, carried, mp.goal) and not mp.akr.compiled.in_collision(carried, 0.03)
        # the same pose moved into an obstacle's footprint (within the base's limits): no hint
        bx, by = mp.akr.base_dof("base_x"), mp.akr.base_dof("base_y")
        lo, hi = mp.akr.compiled.lower, mp.akr.compiled.upper
        xs, ys = np.meshgrid(np.linspace(lo[bx], hi[bx], 61), np.linspace(lo[by], hi[by], 61))
        poses = np.c_[xs.ravel(), ys.ravel()]
        yaw = push.carried_base[2]
        walled = poses[~mp.scene.footprint.free_poses(poses, np.full(len(poses), yaw))][0]
        assert replace(push, carried_base=(*walled, yaw)).carried_configuration() is None


def test_reuse_is_one_stack_file_away(tmp_path):
    """Through the real CLI: `[refiner] reuse = true` plans the drawer, and the second
    action's selection reports the goals it started from."""
    stack = tmp_path / "reuse.toml"
    stack.write_text('method = "akr"\n\n[refiner]\nreuse = true\n')
    out = tmp_path / "plan.json"
    status, _, err = run_cli("plan", "kitchen_drawer", "--stack", str(stack), "--seed", "1", "--quiet",
                             "--out", str(out))
    assert status == 0, err
    steps = json.loads(out.read_text())["steps"]
    assert steps[1]["info"]["refiner"]["known"] >= 1
