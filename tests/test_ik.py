"""IK seeds solved several at a time: each exactly as if solved alone, and goals judged in
the order their seeds were drawn."""

import numpy as np
import pytest

from smmp.actions import PlanningSettings
from smmp.ik import IKSettings, sample_goal_configurations, solve_ik, solve_ik_stream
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


def test_a_none_seed_means_none_for_now(pick):
    """The stream iterates the seeds in flight and asks again; it ends when the seeds do (or
    when none is in flight to wait for)."""
    mp, seeds = pick

    def gappy():
        for q0 in seeds[:4]:
            yield q0
            yield None

    got = list(solve_ik_stream(mp.akr, mp.goal, gappy(), 8, collision_margin=0.02, resting=mp.resting_pairs))
    assert sorted(k for k, _, _ in got) == [0, 1, 2, 3]


def test_goals_are_those_of_one_seed_after_another(pick):
    """Sampling keeps the first valid goals in the order the seeds were drawn, whichever
    seed's solve finished first, and counts as tries exactly the seeds judged."""
    mp, seeds = pick
    drawn = iter(seeds)
    goals, report = sample_goal_configurations(mp.akr, mp.goal, lambda rng: next(drawn), np.random.default_rng(0),
                                               max_solutions=3, max_tries=len(seeds), collision_margin=0.02,
                                               settings=IKSettings(), resting=mp.resting_pairs)
    one_by_one = []
    for k, q0 in enumerate(seeds):
        q, ok = solve_ik(mp.akr, mp.goal, q0, collision_margin=0.02, resting=mp.resting_pairs)
        if ok:
            one_by_one.append((k, q))
        if len(one_by_one) == 3:
            break
    assert len(goals) == 3 and report.tries == one_by_one[-1][0] + 1
    for q, (_, expected) in zip(goals, one_by_one):
        assert np.allclose(q, expected, atol=1e-2)
