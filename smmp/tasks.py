"""Where a problem's action sequence comes from: pinned in the folder, else the task planner."""

from __future__ import annotations

from smmp.actions import ActionSpec, parse_action


def actions_for(problem, stack, registry) -> tuple[list[ActionSpec], dict]:
    """The actions to plan and a record of how they were obtained (for the result file)."""
    if problem.actions:
        specs = [parse_action(problem, a.name, a.args) for a in problem.actions]
        return specs, {"source": "pinned", "time_s": 0.0}
    from smmp.binding import plan_symbolic  # task layer: PDDL problem -> bound actions

    return plan_symbolic(problem, stack, registry)
