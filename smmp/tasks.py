"""Where a problem's action sequence comes from: pinned in the folder, else the task planner.

Task planning runs the stack's ``task_planner`` on the folder's ``problem.pddl`` with the
bundled AKR domain and binds the plan to scene objects, grasps and goals
(:mod:`smmp.binding`); its wall time counts towards the plan's planning time.
"""

from __future__ import annotations

import time

from smmp.actions import ActionSpec, parse_action
from smmp.errors import SmmpError


def actions_for(problem, stack, registry) -> tuple[list[ActionSpec], dict]:
    """The actions to plan and a record of how they were obtained (for the result file)."""
    if problem.actions:
        specs = [parse_action(problem, a.name, a.args) for a in problem.actions]
        return specs, {"source": "pinned", "time_s": 0.0}
    from smmp.binding import plan_problem

    planner = stack.create(registry, "task_planner")
    t0 = time.perf_counter()
    result, requests = plan_problem(problem, planner)
    elapsed = time.perf_counter() - t0
    if not result.solved:
        raise SmmpError(f"{problem.pddl}: task planning {result.status}: {result.message or 'no plan'}")
    specs = []
    for req in requests:
        if req.verb == "goto-akr":
            raise SmmpError(f"{problem.pddl}: plan step goto-akr({req.pose}): the motion layer executes "
                            "pick-akr and place-akr only; pin the actions in scene.toml instead")
        specs.append(parse_action(problem, req.verb, (req.object, req.grasp if req.verb == "pick-akr" else req.goal)))
    record = {"source": "task_planner", "planner": stack.choices["task_planner"].name, "time_s": elapsed,
              "plan": [f"{n}({', '.join(a)})" for n, a in result.actions], "search_time_s": result.search_time,
              "expanded": result.expanded, "generated": result.generated}
    return specs, record
