"""How a plan recovers from a failed action while its budget lasts: the previous action
re-planned to a goal unlike those that led to the failure, sampled afresh once its ranked
goals are spent; an action with no way back goes on with its own next goals. Each counts as a backtrack."""

import time

import numpy as np

from smmp import Planner
from smmp.actions import PlanningSettings
from smmp.components import Component
from smmp.hookspecs import hookimpl
from smmp.motion import Failure, failed
from smmp.refine import GoalSelection
from smmp.registry import Registry, make_plugin_manager
from smmp.stack import stack_from_dict


class Picky:
    """trajopt, except that it refuses the first ``refuse_picks`` pick attempts and every
    place that starts from one of the first ``refuse_from`` distinct pick poses."""

    def __init__(self, registry, refuse_picks: int = 0, refuse_from: int = 0):
        self.inner = registry.create("motion_backend", stack_from_dict({"method": "akr"}, registry, "t")
                                     .choices["motion_backend"])
        self.refuse_picks, self.refuse_from = refuse_picks, refuse_from
        self.picks = 0
        self.place_starts: list[np.ndarray] = []

    def solve(self, problem, query, initialiser):
        if str(problem.action).startswith("pick-akr"):
            self.picks += 1
            if self.picks <= self.refuse_picks:
                return failed(Failure.NO_PATH, "refused pick")
        else:
            start = problem.q_start[problem.akr.base_dofs]
            if not any(np.allclose(start, s) for s in self.place_starts):
                self.place_starts.append(start)
            if len(self.place_starts) <= self.refuse_from:
                return failed(Failure.NO_PATH, "refused place from this pick")
        return self.inner.solve(problem, query, initialiser)


class BestOnly:
    """The ``nearest`` refiner's best goal only; records every request it is asked (the
    action, and its generator's state: which sample it draws)."""

    def __init__(self, registry, asked: list):
        self.inner = registry.create("refiner", stack_from_dict({"method": "akr", "refiner": {"name": "nearest"}},
                                                                registry, "t").choices["refiner"])
        self.asked = asked

    def select_goals(self, request):
        self.asked.append((str(request.problem.action), request.rng.bit_generator.state["state"]["state"]))
        selection = self.inner.select_goals(request)
        return type(selection)(selection.goals[:1], selection.info, selection.why_none)


def planner_with(backend_args: dict, refiner: dict, settings: PlanningSettings, asked: list | None = None) -> Planner:
    holder = {}

    class Plugin:
        @hookimpl
        def smmp_motion_backends(self):
            return [Component("motion_backend", "picky", lambda: Picky(holder["registry"], **backend_args))]

        @hookimpl
        def smmp_refiners(self):
            return [Component("refiner", "best-only", lambda: BestOnly(holder["registry"], asked))]

    registry = Registry(make_plugin_manager(plugins=[Plugin()]))
    holder["registry"] = registry
    stack = stack_from_dict({"method": "akr", "motion_backend": {"name": "picky"}, "refiner": refiner}, registry, "t")
    return Planner("kitchen_drawer", stack=stack, registry=registry, settings=settings)


def test_a_backtrack_that_finds_the_ranked_goals_spent_asks_for_a_fresh_sample():
    """One goal per request: the backtrack after the refused place has no ranked pick left,
    so the pick is requested again, seeded afresh (a new sample, not the same one)."""
    asked: list = []
    planner = planner_with({"refuse_from": 1}, {"name": "best-only"},
                           PlanningSettings(time_budget=10.0, goal_tries=1, backtracks=2), asked)
    planner.plan(seed=0)
    picks = [r for action, r in asked if action.startswith("pick-akr")]
    assert len(picks) >= 2 and len(set(picks)) == len(picks)


def test_the_first_action_goes_on_with_its_next_goals_when_there_is_no_way_back():
    planner = planner_with({"refuse_picks": 2}, {"name": "window"}, PlanningSettings(time_budget=30.0, goal_tries=2))
    lines = []
    result = planner.plan(seed=0, progress=lines.append)
    assert result.success, result.failure_reason
    back = lines.index("  backtrack 1: [1/2] pick-akr(drawer, handle) goes on to its next goals (6 left)")
    assert any(line.startswith("[1/2] pick-akr(drawer, handle) ok") for line in lines[back:])
    assert result.steps[0].info["backtracks"] == 1
    assert result.steps[0].info["goals_tried"] <= 6  # of its second visit's goals only


def test_backtracking_stops_at_its_count():
    planner = planner_with({"refuse_from": 100}, {"name": "window"},
                           PlanningSettings(time_budget=10.0, goal_tries=1, backtracks=3))
    lines = []
    result = planner.plan(seed=0, progress=lines.append)
    assert not result.success
    assert sum("backtrack" in line for line in lines) == 3


class NoPlaceSlowRefill:
    """The ``nearest`` refiner's best pick goal at the first request; no goal at all for the
    place; every later pick request (a backtrack's fresh sample) takes its whole budget and
    finds nothing, as sampling in a crowded scene does."""

    def __init__(self, registry):
        self.inner = BestOnly(registry, [])
        self.picks = 0

    def select_goals(self, request):
        if not str(request.problem.action).startswith("pick-akr"):
            return GoalSelection((), why_none="0 goals: the shelf is full")
        self.picks += 1
        if self.picks == 1:
            return self.inner.select_goals(request)
        while not request.deadline.expired():
            time.sleep(0.02)
        return GoalSelection((), why_none="out of time")


def test_a_plan_whose_budget_runs_out_while_it_samples_an_earlier_action_afresh_is_a_timeout():
    """The place finds no goal, the plan goes back to the pick, and the budget runs out
    while the pick's goals are sampled afresh: the plan stopped for want of time, and says
    what it was backtracking from (not the place's own no-goal, as if nothing were left)."""
    holder = {}

    class Plugin:
        @hookimpl
        def smmp_refiners(self):
            return [Component("refiner", "no-place", lambda: NoPlaceSlowRefill(holder["registry"]))]

    registry = holder["registry"] = Registry(make_plugin_manager(plugins=[Plugin()]))
    stack = stack_from_dict({"method": "akr", "refiner": {"name": "no-place"}}, registry, "t")
    result = Planner("kitchen_drawer", stack=stack, registry=registry,
                     settings=PlanningSettings(time_budget=3.0, goal_tries=1)).plan(seed=0)
    assert not result.success and result.failure is Failure.TIMEOUT, result.failure_reason
    assert "last failed: no-goal" in result.failure_reason and "the shelf is full" in result.failure_reason
