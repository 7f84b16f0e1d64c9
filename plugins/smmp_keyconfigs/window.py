"""Plan refinement with look-ahead (paper Alg. 2, "Select KCS").

For the current action and the next ``window`` ones, sample valid goal configurations by
IK (Alg. 3), down-sample each set to ``clusters`` key configurations with k-means++ on the
base pose (x, y, yaw; the member nearest each centroid represents it), keep the chains of
key configurations whose consecutive bases the A* map connects, and return the current
action's configuration of the chain of least weighted squared travel of base and arm.
With ``order = "random"`` the current action's key configurations come in a seeded random
order instead, and nothing is looked ahead: the paper's ablation setting "l = 0" (a random
valid goal).

Each look-ahead action's configurations are pooled from every branch: for each key
configuration of the previous action, a share of the candidates is sampled in the world
that configuration leads to (``next_request(q)``), and the pooled set is down-sampled as
usual. We first sampled in one branch only (the first key configuration's world), as
the paper describes; but the next action's IK seeds depend on where this one leaves the
robot (a door's opening is seeded around the base carried along with the handle), so
one branch's samples judged every other branch by the wrong continuations. Each branch
samples ``candidates`` / branches goals but at least 2, with at least ``max_tries // 4``
tries, so the look-ahead costs about two layers more than before (one goal per branch
halved the drawer's goal selection but did worse on the long scenes: docs/benchmarks.md).
Travel between consecutive key configurations turns the heading the short way (each
action's heading limits are a full turn centred on its start: ``smmp.actions.heading_window``).

With ``reuse`` (off by default), the look-ahead's samples of the next action are not thrown
away: the selection hands them on (``GoalSelection.next_goals``), the orchestrator gives
them to the next action's request as ``known`` hints, and that action's own layer starts
from those still valid in the world it really starts in (``smmp.refine.known_goals``) and
samples only what is missing; the hints also hold the configuration carried along with a
held object when the base can follow it rigidly (``ActionProblem.carried_configuration``:
a drawer pulled out, a door pulled open), tried before any random seed. It makes the door
and drawer about a third faster, and the door's slow tail (second goals, backtracks)
mostly disappears; but on the long-horizon scenes it spent a fifth more arm motion and lost
successes (docs/benchmarks.md, "Look-ahead samples handed on"), so ``akr`` leaves it off.
Without it, the window refiner ignores ``known`` and samples exactly as before.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2

from smmp import angles
from smmp.ik import GoalSampling, into_limits
from smmp.refine import GoalRequest, GoalSelection, candidate_goals, known_goals


def downsample(configs: list[np.ndarray], base_dofs, k: int, rng: np.random.Generator) -> list[np.ndarray]:
    """At most ``k`` representatives: k-means++ on the base pose, member nearest each centroid."""
    if len(configs) <= k:
        return list(configs)
    X = np.array([q[base_dofs] for q in configs])
    if len(np.unique(X, axis=0)) <= k:  # k-means++ cannot seed more centroids than distinct points
        return [configs[i] for i in np.unique(X, axis=0, return_index=True)[1]]
    with warnings.catch_warnings():  # an empty cluster is expected (duplicate bases): skipped below
        warnings.filterwarnings("ignore", "One of the clusters is empty", UserWarning)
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
    """Paper's KCS cost between consecutive key configurations: ||W (q_a - q_b)||^2, the
    base's heading turned the short way (each action's heading limits are a full turn
    centred on where it starts: smmp.actions.heading_window)."""
    a, w = _robot_part(req_a, qa)
    b, _ = _robot_part(req_b, qb)
    d = a - b
    yaw = req_a.problem.akr.base_dof("base_yaw")
    if yaw is not None:
        k = list(req_a.problem.akr.base_dofs).index(yaw)
        d[k] = angles.turn(d[k])
    return float(np.sum((w * d) ** 2))


@dataclass
class WindowRefiner:
    window: int
    candidates: int
    clusters: int
    max_tries: int
    collision_margin: float
    base_clearance: float
    order: str = "travel"  # "random": the valid goals in a seeded random order (the ablation's l = 0)
    reuse: bool = False  # start from the request's known goals (see the module docstring)

    def _layer(self, request: GoalRequest) -> tuple[list[np.ndarray], GoalSampling, int]:
        """The action's key configurations, its sampling report and how many of them the
        previous action's look-ahead had sampled already (only the rest is sampled now)."""
        known = known_goals(request, self.collision_margin, self.base_clearance) if self.reuse else []
        found, report = [], GoalSampling(0, 0)
        if len(known) < self.candidates:
            found, report = candidate_goals(request, self.candidates - len(known), self.max_tries,
                                            self.collision_margin, self.base_clearance)
        configs = known + found
        return downsample(configs, request.problem.akr.base_dofs, self.clusters, request.rng), report, len(known)

    def _pooled_layer(self, prev_req: GoalRequest, prev: list[np.ndarray]):
        """The next action's request in the first world of ``prev`` (for the chain's
        bookkeeping), its key configurations pooled from the worlds of every one of ``prev``,
        and every valid goal sampled there (for the next action's own layer)."""
        share = max(2, -(-self.candidates // len(prev)))
        tries = max(share, self.max_tries // len(prev), self.max_tries // 4)
        first, pooled = None, []
        for q in prev:
            if prev_req.deadline.expired():
                break
            nxt = prev_req.next_request(q)
            if nxt is None:
                return None, [], []
            first = first or nxt
            found = known_goals(nxt, self.collision_margin, self.base_clearance)[:share] if self.reuse else []
            if len(found) < share:
                found += candidate_goals(nxt, share - len(found), tries, self.collision_margin, self.base_clearance)[0]
            pooled.extend(into_limits(first.problem.akr, q) for q in found)  # headings in one window
        if first is None:
            return None, [], []
        return first, downsample(pooled, first.problem.akr.base_dofs, self.clusters, first.rng), pooled

    def select_goals(self, request: GoalRequest) -> GoalSelection:
        first, report, known = self._layer(request)
        layers = [(request, first)]
        info = {"layers": 1, "sampling": report.describe(), "known": known}
        if not first:
            return GoalSelection((), info, why_none=report.describe())
        if self.order == "random":  # no ranking at all: what refinement is measured against
            shuffled = request.rng.permutation(len(first))
            return GoalSelection(tuple(first[k] for k in shuffled), info)
        next_goals: list[np.ndarray] = []
        for _ in range(self.window):
            prev_req, prev = layers[-1]
            if prev_req.next_request is None or request.deadline.expired():
                break
            nxt, configs, sampled = self._pooled_layer(prev_req, prev)
            if nxt is None:
                break
            if len(layers) == 1:
                next_goals = sampled
            if not configs:
                break  # nothing to learn from further ahead
            layers.append((nxt, configs))
        # dynamic programming over the layers: cost of the best feasible chain ending at each config
        start = request.origin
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
        return GoalSelection(tuple(first[k] for k in order), {**info, "layers": len(layers)},
                             next_goals=tuple(next_goals) if self.reuse else ())
