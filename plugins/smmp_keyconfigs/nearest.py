"""Single-action goal selection (no look-ahead, the paper's ``l = 0``).

Samples valid goal configurations by IK from seeded random starts and keeps the one of
least weighted travel from the current configuration, like the authors' goal choice
"by weighted joint distance".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smmp.ik import weighted_distance
from smmp.refine import GoalRequest, GoalSelection, candidate_goals


@dataclass
class NearestGoal:
    candidates: int
    max_tries: int
    collision_margin: float
    base_clearance: float

    def select_goals(self, request: GoalRequest) -> GoalSelection:
        found, report = candidate_goals(request, self.candidates, self.max_tries, self.collision_margin,
                                        self.base_clearance)
        q0 = request.origin
        costs = [weighted_distance(q0, q, request.weights) for q in found]
        return GoalSelection(tuple(found[k] for k in np.argsort(costs, kind="stable")), {"sampling": report.describe()},
                             why_none="" if found else report.describe())
