"""Imported once by the planner server (:mod:`.server`), so each forked call starts warm:
Unified Planning, the engines and the validator are imported and a tiny problem is parsed
(building the PDDL grammar) before any request arrives."""

import importlib

from unified_planning.io import PDDLReader
from unified_planning.shortcuts import OneshotPlanner, PlanValidator, get_environment

import smmp_taskplan.engine  # noqa: F401

get_environment().credits_stream = None
for _module in ("up_fast_downward", "up_enhsp", "lapkt.planner", "lapkt.pddl.tarski"):
    try:
        importlib.import_module(_module)
    except ImportError:  # optional engine
        pass

_DOMAIN = "(define (domain warm) (:predicates (p)) (:action a :parameters () :precondition () :effect (p)))"
_PROBLEM = "(define (problem warm) (:domain warm) (:init) (:goal (p)))"
try:
    _problem = PDDLReader().parse_problem_string(_DOMAIN, _PROBLEM)
    with OneshotPlanner(name="fast-downward"):
        pass
    with PlanValidator(name="sequential_plan_validator"):
        pass
    _problem.kind  # noqa: B018
except Exception:  # noqa: BLE001 - warming is an optimisation only
    pass
