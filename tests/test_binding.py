"""Binding symbolic AKR actions to motion requests (object, grasp, goal of a scene)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import pytest

from smmp.binding import MotionRequest, bind_action, bind_plan
from smmp.errors import SmmpError

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"


@dataclass
class Obj:  # the two fields binding reads from smmp.problem.SceneObject
    grasps: dict = field(default_factory=dict)
    goals: dict = field(default_factory=dict)


SCENE = {"door": Obj(grasps={"handle": "GRASP"}, goals={"opened": "GOAL"}),
         "Cup": Obj(grasps={"rim": "G2"}, goals={"onTable": "G3"})}


def test_pick_and_place_in_the_akr_domain_layout_bind_to_grasp_and_goal():
    pick = bind_action(("pick-akr", ("robot", "door", "handle", "closed")), SCENE)
    place = bind_action(("place-akr", ("robot", "door", "opened")), SCENE)
    assert pick == MotionRequest("pick-akr", object="door", grasp="handle", grasp_spec="GRASP",
                                 source=("pick-akr", ("robot", "door", "handle", "closed")))
    assert (place.object, place.goal, place.goal_spec) == ("door", "opened", "GOAL")
    assert str(pick) == "pick-akr(door, handle)" and place.short() == ("place-akr", ("door", "opened"))


def test_the_short_form_and_lower_cased_planner_names_bind_too():
    assert bind_action(("pick-akr", ("door", "handle")), SCENE).grasp == "handle"
    req = bind_action(("place-akr", ("robot", "cup", "ontable")), SCENE)  # UP lower-cases names
    assert (req.object, req.goal, req.goal_spec) == ("Cup", "onTable", "G3")


def test_goto_binds_to_a_pose_name():
    req = bind_action(("goto-akr", ("robot", "broom-rack", "home")), SCENE)
    assert req.verb == "goto-akr" and req.pose == "home" and req.object is None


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
    problem_mod = pytest.importorskip("smmp.problem")
    from smmp.binding import plan_problem

    problem = problem_mod.load_problem(PROBLEMS / name)
    assert problem.pddl is not None and problem.pddl.name == "problem.pddl"
    result, requests = plan_problem(problem)
    assert result.solved and result.valid
    assert [str(r) for r in requests] == [f"pick-akr({obj}, handle)", f"place-akr({obj}, opened)"]
    assert requests[0].grasp_spec is problem.scene.objects[obj].grasps["handle"]
    assert requests[1].goal_spec is problem.scene.objects[obj].goals["opened"]
    assert [r.short() for r in requests] == [("pick-akr", (obj, "handle")), ("place-akr", (obj, "opened"))]
