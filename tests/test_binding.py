"""Binding symbolic AKR actions to motion requests (object, grasp, goal of a scene)."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from smmp.binding import Action, bind_action, bind_plan
from smmp.errors import SmmpError



@dataclass
class Obj:  # the two fields binding reads from smmp.problem.SceneObject
    grasps: dict = field(default_factory=dict)
    goals: dict = field(default_factory=dict)


SCENE = {"door": Obj(grasps={"handle": "GRASP"}, goals={"opened": "GOAL"}),
         "Cup": Obj(grasps={"rim": "G2"}, goals={"onTable": "G3"})}


def test_pick_and_place_in_the_akr_domain_layout_bind_to_grasp_and_goal():
    pick = bind_action(("pick-akr", ("robot", "door", "handle", "closed")), SCENE)
    place = bind_action(("place-akr", ("robot", "door", "opened")), SCENE)
    assert pick == Action("pick-akr", "door", "handle")
    assert pick.source == ("pick-akr", ("robot", "door", "handle", "closed"))
    assert (place.verb, place.object, place.param) == ("place-akr", "door", "opened")
    assert str(pick) == "pick-akr(door, handle)" and str(place) == "place-akr(door, opened)"


def test_the_short_form_and_lower_cased_planner_names_bind_too():
    assert bind_action(("pick-akr", ("door", "handle")), SCENE).param == "handle"
    req = bind_action(("place-akr", ("robot", "cup", "ontable")), SCENE)  # UP lower-cases names
    assert (req.object, req.param) == ("Cup", "onTable")


def test_goto_is_refused_with_the_reason():
    with pytest.raises(SmmpError, match="the motion layer executes pick-akr and place-akr only"):
        bind_action(("goto-akr", ("robot", "broom-rack", "home")), SCENE)


@pytest.mark.parametrize("action, message", [
    (("pick-akr", ("robot", "window", "handle", "closed")), "no scene object 'window' (known: Cup, door)"),
    (("pick-akr", ("robot", "door", "knob", "closed")), "no grasp of 'door' 'knob' (known: handle)"),
    (("place-akr", ("robot", "door", "ajar")), "no goal of 'door' 'ajar' (known: opened)"),
    (("move-base", ("robot", "a", "b")), "not an AKR action"),
    (("place-akr", ("robot", "door", "opened", "x")), "expected arguments"),
])
def test_names_that_do_not_exist_are_one_line_errors(action, message):
    with pytest.raises(SmmpError, match=message.replace("(", r"\(").replace(")", r"\)")) as info:
        bind_action(action, SCENE, where="problem.pddl")
    assert str(info.value).startswith("problem.pddl: action ") and "\n" not in str(info.value)


def test_a_plan_binds_step_by_step_and_names_the_failing_step():
    reqs = bind_plan([("pick-akr", ("robot", "door", "handle", "closed")), ("place-akr", ("robot", "door", "opened"))], SCENE)
    assert [str(r) for r in reqs] == ["pick-akr(door, handle)", "place-akr(door, opened)"]
    with pytest.raises(SmmpError, match="plan: step 2: action"):
        bind_plan([("pick-akr", ("door", "handle")), ("place-akr", ("door", "shut"))], SCENE)


@pytest.mark.parametrize("name, obj", [("door_corridor", "door"), ("kitchen_drawer", "drawer")])
def test_problem_folders_plan_and_bind_to_their_scene(name, obj):
    from smmp.planner import Planner

    planner = Planner(name)
    assert planner.problem.pddl is not None and planner.problem.pddl.name == "problem.pddl"
    task = planner.task_plan()
    assert task.solved and task.record["source"] == "task_planner"
    assert list(task.actions) == [Action("pick-akr", obj, "handle"), Action("place-akr", obj, "opened")]
    assert task.actions[0].source[1][1] == obj  # the ground action it came from


def test_identical_task_planning_inputs_search_once():
    """Two planners on the same problem and planner configuration: one search, the same plan."""
    from smmp.planner import Planner
    from smmp.taskplan import plan_key

    first, second = Planner("kitchen_drawer").task_plan(), Planner("kitchen_drawer").task_plan()
    assert second.record["cached"] and second.actions == first.actions
    assert second.record["plan"] == first.record["plan"]
    p = Planner("kitchen_drawer").problem.pddl
    from smmp.taskplan import domain_path

    assert plan_key(domain_path("akr"), p, "fast-downward", {"alias": "lama-first"}) != plan_key(
        domain_path("akr"), p, "fast-downward", {"alias": "seq-opt-lmcut"})
