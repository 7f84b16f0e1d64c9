"""IK seeds solved several at a time: each as if solved alone, goals taken as their solves
finish."""

import numpy as np
import pytest

from smmp.actions import PlanningSettings
from smmp.ik import SEEDS_IN_FLIGHT, IKSettings, sample_goal_configurations, solve_ik, solve_ik_stream
from smmp.motion import Deadline
from smmp.orchestrator import action_request
from smmp.planner import Planner


@pytest.fixture(scope="module", params=["door_corridor", "kitchen_drawer"])
def pick(request):
    """The first action's problem and 24 IK seeds of its own seeder."""
    planner = Planner(request.param)
    problem, actions, world = planner.problem, planner.task_plan().actions, planner.initial_world(seed=0)
    ap, goal_request = action_request(problem, actions, 0, world, 0, PlanningSettings(), Deadline(30.0))
    rng = np.random.default_rng(3)
    return ap.problem, [goal_request.seeder(rng) for _ in range(24)]


def test_seeds_in_flight_together_are_solved_as_if_alone(pick):
    mp, seeds = pick
    alone = [solve_ik(mp.akr, mp.goal, q0, collision_margin=0.02, resting=mp.resting_pairs) for q0 in seeds]
    together = list(solve_ik_stream(mp.akr, mp.goal, iter(seeds), 8, collision_margin=0.02,
                                    resting=mp.resting_pairs))
    assert sorted(k for k, _, _ in together) == list(range(len(seeds)))
    assert any(ok for _, ok in alone) and not all(ok for _, ok in alone)  # both outcomes are exercised
    for k, q, ok in together:
        assert ok == alone[k][1]
        if ok:  # the same solution, up to round-off of the stacked solves that iterations amplify
            assert np.allclose(q, alone[k][0], atol=1e-2)


def test_goals_are_the_first_valid_solves_to_finish(pick):
    """Sampling keeps the first valid goals as their solves finish (not in the order the
    seeds were drawn) and counts the finished solves as tries."""
    mp, seeds = pick
    drawn = iter(seeds)
    goals, report = sample_goal_configurations(mp.akr, mp.goal, lambda rng: next(drawn), np.random.default_rng(0),
                                               max_solutions=3, max_tries=len(seeds), collision_margin=0.02,
                                               settings=IKSettings(), resting=mp.resting_pairs)
    finished = list(solve_ik_stream(mp.akr, mp.goal, iter(seeds), SEEDS_IN_FLIGHT, collision_margin=0.02,
                                    resting=mp.resting_pairs))
    valid = [n for n, (_, _, ok) in enumerate(finished) if ok][:3]
    assert len(goals) == 3 and report.solutions == 3 and report.tries == valid[-1] + 1
    for q, n in zip(goals, valid):
        assert np.array_equal(q, finished[n][1])


@pytest.mark.parametrize("name", ["door_corridor", "kitchen_drawer"])
def test_seeds_start_where_the_base_can_end(name):
    """IK keeps the base out of the static obstacles all the way, so every action's seeds
    put it only where the grid reaches from the action's start (door: not behind the
    end wall), with the box clear of every footprint."""
    from smmp.actions import apply_action

    planner = Planner(name)
    problem, actions, world = planner.problem, planner.task_plan().actions, planner.initial_world(seed=0)
    for i in range(len(actions)):
        ap, request = action_request(problem, actions, i, world, 0, PlanningSettings(), Deadline(30.0))
        mp, rng = ap.problem, np.random.default_rng(i)
        base = mp.akr.base_dofs
        seeds = np.array([request.seeder(rng) for _ in range(64)])
        start = mp.q_start[base[:2]]
        assert mp.scene.grid.reachable_many(start, seeds[:, base[:2]]).all()
        assert mp.scene.footprint.free_poses(seeds[:, base[:2]], seeds[:, base[2]]).all()
        goals, _ = sample_goal_configurations(mp.akr, mp.goal, request.seeder, rng, max_solutions=1, max_tries=200,
                                              collision_margin=0.02, resting=mp.resting_pairs)
        world = apply_action(problem, world, ap, goals[0])


def test_seeds_gather_around_a_carried_base_only_where_it_can_stand():
    """Half of the seeds spread around the base carried along with the object, unless that
    pose is not free: then its free neighbours line an obstacle, and every seed is drawn
    in the annulus around the target instead."""
    from smmp.ik import base_seeder

    planner = Planner("door_corridor")
    problem, actions, world = planner.problem, planner.task_plan().actions, planner.initial_world(seed=0)
    ap, _ = action_request(problem, actions, 0, world, 0, PlanningSettings(), Deadline(30.0))
    akr, q = ap.problem.akr, ap.problem.q_start
    target, reach = np.array([0.0, 0.0]), (0.5, 1.0)
    free_x = lambda xy, yaw: xy[:, 0] > -2.0  # a wall along x = -2

    def distances(near):
        seeder = base_seeder(akr, q, target, reach, free_pose=free_x, near=near)
        rng = np.random.default_rng(0)
        return np.array([np.linalg.norm(seeder(rng)[akr.base_dofs[:2]] - target) for _ in range(200)])

    assert np.mean(distances((4.0, 0.0, 0.0)) > 2.0) > 0.3  # a free carried pose: about half around it
    within = distances((-2.5, 0.0, 0.0))  # behind the wall
    assert np.all((within >= reach[0]) & (within <= reach[1]))


def test_a_seed_back_where_it_was_two_iterations_ago_is_caught_in_a_cycle(pick):
    """A seed whose iterates go A, B, A is caught between two points and stops; one that
    moves on (A, B, C) or stands still (A, A, A) is not (``_Flight._cycling``)."""
    from smmp.ik import _Flight

    mp, seeds = pick
    a = seeds[0]
    b, c = a + 0.4 * np.eye(len(a))[0], a + 0.4 * np.eye(len(a))[1]

    def verdicts(path):
        flight = _Flight(mp.akr, mp.goal, IKSettings(), None, 0.02, None, False)
        flight.add(0, path[0])
        out = []
        for q in path:
            flight.Q[0] = q
            out.append(bool(flight._cycling()[0]))
        return out

    assert verdicts([a, b, a + 1e-4 * (b - a)]) == [False, False, True]
    assert verdicts([a, b, c]) == [False, False, False]
    assert verdicts([a, a, a]) == [False, False, False]
