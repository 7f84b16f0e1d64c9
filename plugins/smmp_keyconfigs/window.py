"""Plan refinement with look-ahead (paper Alg. 2, "Select KCS").

For the current action and the next ``window`` ones, sample valid goal configurations by
IK (Alg. 3), down-sample each set to ``clusters`` key configurations with k-means++ on the
base pose (x, y, yaw; the member nearest each centroid represents it), keep the chains of
key configurations whose consecutive bases the A* map connects, and return the current
action's configuration of the chain of least weighted squared travel of base and arm.
With ``order = "random"`` the current action's key configurations come in a seeded random
order instead, and nothing is looked ahead: the paper's ablation setting "l = 0" (a random
valid goal).

As in the paper, each look-ahead action's configurations are sampled once (here in the
world reached through the first key configuration of the previous action), not once per
branch: the grasp is the same in every branch, so the sets differ little, and sampling per
branch would multiply the cost by the number of branches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2

from smmp.ik import GoalSampling
from smmp.refine import GoalRequest, GoalSelection, candidate_goals


def downsample(configs: list[np.ndarray], base_dofs, k: int, rng: np.random.Generator) -> list[np.ndarray]:
    """At most ``k`` representatives: k-means++ on the base pose, member nearest each centroid."""
    if len(configs) <= k:
        return list(configs)
    X = np.array([q[base_dofs] for q in configs])
    centroids, labels = kmeans2(X, k, minit="++", seed=rng)
    reps = []
    for c in range(k):
        members = np.nonzero(labels == c)[0]
        if len(members):
            reps.append(configs[members[np.argmin(np.linalg.norm(X[members] - centroids[c], axis=1))]])
    return reps


def _robot_part(request: GoalRequest, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Base+arm values and their weights (AKRs of successive actions differ in object joints)."""
    akr = request.problem.akr
    idx = np.concatenate([akr.base_dofs, akr.arm_dofs])
    return q[idx], request.weights[idx]


def travel(req_a: GoalRequest, qa: np.ndarray, req_b: GoalRequest, qb: np.ndarray) -> float:
    """Paper's KCS cost between consecutive key configurations: ||W (q_a - q_b)||^2."""
    a, w = _robot_part(req_a, qa)
    b, _ = _robot_part(req_b, qb)
    return float(np.sum((w * (a - b)) ** 2))


@dataclass
class WindowRefiner:
    window: int
    candidates: int
    clusters: int
    max_tries: int
    collision_margin: float
    base_clearance: float
    order: str = "travel"  # "random": the valid goals in a seeded random order (the ablation's l = 0)

    def _layer(self, request: GoalRequest) -> tuple[list[np.ndarray], GoalSampling]:
        found, report = candidate_goals(request, self.candidates, self.max_tries, self.collision_margin,
                                        self.base_clearance)
        return downsample(found, request.problem.akr.base_dofs, self.clusters, request.rng), report

    def select_goals(self, request: GoalRequest) -> GoalSelection:
        first, report = self._layer(request)
        layers = [(request, first)]
        if not first:
            return GoalSelection((), {"layers": 1, "sampling": report.describe()}, why_none=report.describe())
        if self.order == "random":  # no ranking at all: what refinement is measured against
            shuffled = request.rng.permutation(len(first))
            return GoalSelection(tuple(first[k] for k in shuffled), {"layers": 1, "sampling": report.describe()})
        for _ in range(self.window):
            prev_req, prev = layers[-1]
            if prev_req.next_request is None or request.deadline.expired():
                break
            nxt = prev_req.next_request(prev[0])
            if nxt is None:
                break
            configs, _ = self._layer(nxt)
            if not configs:
                break  # nothing to learn from further ahead
            layers.append((nxt, configs))
        # dynamic programming over the layers: cost of the best feasible chain ending at each config
        start = request.problem.q_start
        cost = [travel(request, start, request, q) for q in layers[0][1]]
        back: list[list[int]] = []
        for (req_a, qa_list), (req_b, qb_list) in zip(layers, layers[1:]):
            grid, base = req_b.problem.scene.grid, req_b.problem.akr.base_dofs[:2]
            new_cost, new_back = [], []
            for qb in qb_list:
                best, arg = np.inf, -1
                for j, qa in enumerate(qa_list):
                    if not np.isfinite(cost[j]):
                        continue
                    a_base = qa[req_a.problem.akr.base_dofs[:2]]
                    if grid is not None and not grid.reachable(a_base, qb[base]):
                        continue
                    c = cost[j] + travel(req_a, qa, req_b, qb)
                    if c < best:
                        best, arg = c, j
                new_cost.append(best)
                new_back.append(arg)
            if not np.any(np.isfinite(new_cost)):
                break  # no feasible continuation: judge by the layers so far
            cost = new_cost
            back.append(new_back)
        # rank the current action's key configurations by the best chain through each
        best_first = np.full(len(layers[0][1]), np.inf)
        for end, c in enumerate(cost):
            k = end
            for b in reversed(back):
                k = b[k]
            if k >= 0:
                best_first[k] = min(best_first[k], c)
        order = np.argsort(best_first, kind="stable")
        return GoalSelection(tuple(first[k] for k in order), {"layers": len(layers), "sampling": report.describe()})
