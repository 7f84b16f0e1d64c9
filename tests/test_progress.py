"""Progress of a plan: each action said as it starts and as it ends (time, goals tried,
the plan's budget used), and every backtrack said, not silent."""

from smmp import Planner
from smmp.actions import PlanningSettings
from smmp.components import Component
from smmp.hookspecs import hookimpl
from smmp.motion import Failure, failed
from smmp.registry import Registry, make_plugin_manager
from smmp.stack import stack_from_dict
from tests.conftest import run_cli


class RefusesPlaces:
    """A motion backend that plans picks with trajopt and refuses every place."""

    def __init__(self, registry):
        self.inner = registry.create("motion_backend", stack_from_dict({"method": "akr"}, registry, "t")
                                     .choices["motion_backend"])

    def solve(self, problem, query, initialiser):
        if str(problem.action).startswith("place-akr"):
            return failed(Failure.NO_PATH, "this backend refuses every place")
        return self.inner.solve(problem, query, initialiser)


def test_a_backtrack_is_said_with_the_action_it_returns_to():
    holder = {}

    class Plugin:
        @hookimpl
        def smmp_motion_backends(self):
            return [Component("motion_backend", "refuses-places", lambda: RefusesPlaces(holder["registry"]))]

    registry = Registry(make_plugin_manager(plugins=[Plugin()]))
    holder["registry"] = registry
    stack = stack_from_dict({"method": "akr", "motion_backend": {"name": "refuses-places"}}, registry, "test")
    lines = []
    result = Planner("kitchen_drawer", stack=stack, registry=registry,
                     settings=PlanningSettings(time_budget=20.0, backtracks=1)).plan(seed=0, progress=lines.append)
    assert not result.success and result.failure is Failure.NO_PATH
    assert lines[0] == "[1/2] pick-akr(drawer, handle) ..."
    assert lines[1].startswith("[1/2] pick-akr(drawer, handle) ok in ") and " tried; elapsed " in lines[1]
    assert lines[3].startswith("[2/2] place-akr(drawer, opened) FAILED (no-path) in ")
    assert lines[4].startswith("  backtrack 1/1: [1/2] pick-akr(drawer, handle) re-planned to its next goal")
    assert lines[5] == "[1/2] pick-akr(drawer, handle) ..."
    assert sum("backtrack" in line for line in lines) == 1


def test_smmp_plan_prints_each_action_as_it_starts_and_ends():
    status, _, stderr = run_cli("plan", "kitchen_drawer", "--seed", "0")
    assert status == 0, stderr
    err = stderr.splitlines()
    assert err[0] == "[1/2] pick-akr(drawer, handle) ..."
    assert err[1].startswith("[1/2] pick-akr(drawer, handle) ok in ") and " of 60 s" in err[1]
    assert err[-1].startswith("[2/2] place-akr(drawer, opened) ok in ")
