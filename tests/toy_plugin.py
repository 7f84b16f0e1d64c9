"""A plugin used by the stack and registry tests (registered directly, not via entry point)."""

from smmp.components import Choice, Component, Method, Param
from smmp.hookspecs import hookimpl


def _make(**params):
    return dict(params)


@hookimpl
def smmp_task_planners():
    return [Component("task_planner", "tp", _make, (Param("timeout", "float", 10.0),))]


@hookimpl
def smmp_refiners():
    return [Component("refiner", "none", _make)]


@hookimpl
def smmp_initialisers():
    return [Component("initialiser", "line", _make, (Param("mode", "str", "a", choices=("a", "b")),))]


@hookimpl
def smmp_motion_backends():
    return [Component("motion_backend", "opt", _make, (
        Param("waypoints", "int", 30), Param("weights", "list[float]", (1.0, 2.0)),
        Param("verbose", "bool", False)))]


@hookimpl
def smmp_methods():
    return [Method("m1", {"task_planner": Choice("tp"), "refiner": Choice("none"),
                          "initialiser": Choice("line", {"mode": "b"}),
                          "motion_backend": Choice("opt", {"waypoints": 20})})]
