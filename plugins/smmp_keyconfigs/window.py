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
In the window's last layer, the branches are sampled in the order of the chains ending
there, and a branch whose chain already costs as much as the best complete chain found is
not sampled at all (branch and bound: travel is never negative). Travel between
consecutive key configurations turns the heading the short way (each action's heading
limits are a full turn centred on its start: ``smmp.actions.heading_window``).

The next action's goals sampled in the world of the goal ranked first are handed on
(``GoalSelection.next_goals``): the orchestrator gives them to that action's first
request as ``known`` hints, and its own layer starts from those IK solves again in the
world it really starts in (``smmp.refine.known_goals``: the pick ends within its
tolerance, not exactly at the goal sampled) and samples only what is missing. They are the
continuation the chain was ranked by (when that world was sampled: the last layer's bound
can leave it out); on the drawer the opening then samples 6 goals, not 8. With ``reuse``
(off by default) the hand-over is the look-ahead's samples of every branch, and the hints
also hold the configuration carried along with a held object when the base can follow it
rigidly (``ActionProblem.carried_configuration``: a drawer pulled out, a door pulled
open), tried before any random seed. It made the door and drawer about a third faster, but
on the long-horizon scenes it spent a fifth more arm motion and lost successes
(docs/benchmarks.md, "Look-ahead samples handed on"): hints sampled around other branches'
bases are not the chosen goal's natural continuation.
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
    reuse: bool = False  # hand on every branch's samples, and hint the carried pose (see the module docstring)

    def _layer(self, request: GoalRequest) -> tuple[list[np.ndarray], GoalSampling, int]:
        """The action's key configurations, its sampling report and how many of them the
        previous action's look-ahead had sampled already (only the rest is sampled now)."""
        known = known_goals(request, self.collision_margin, self.base_clearance, carried=self.reuse)
        found, report = [], GoalSampling(0, 0)
        if len(known) < self.candidates:
            found, report = candidate_goals(request, self.candidates - len(known), self.max_tries,
                                            self.collision_margin, self.base_clearance)
        configs = known + found
        return downsample(configs, request.problem.akr.base_dofs, self.clusters, request.rng), report, len(known)

    def _pooled_layer(self, prev_req: GoalRequest, prev: list[np.ndarray], bound: np.ndarray | None = None):
        """The next action's request in the first world sampled (for the chain's
        bookkeeping), its key configurations pooled from the worlds of ``prev``, every valid
        goal sampled there, and those sampled in each world by the index of its
        configuration in ``prev`` (for the next action's own layer).

        ``bound``: when this is the window's last layer, the cost of the best chain ending at
        each of ``prev``. The worlds are then sampled cheapest first, and one whose chain
        already costs as much as the best complete chain found so far is not sampled: travel
        costs nothing negative, so no continuation can make it the best. On the drawer, five
        of a pick's eight worlds were past that bound."""
        share = max(2, -(-self.candidates // len(prev)))
        tries = max(share, self.max_tries // len(prev), self.max_tries // 4)
        order = range(len(prev)) if bound is None else np.argsort(bound, kind="stable")
        first, best, by_world = None, np.inf, {}
        for k in order:
            if prev_req.deadline.expired() or (bound is not None and bound[k] >= best):
                break
            nxt = prev_req.next_request(prev[k])
            if nxt is None:
                return None, [], [], {}
            first = first or nxt
            found = known_goals(nxt, self.collision_margin, self.base_clearance)[:share] if self.reuse else []
            if len(found) < share:
                found += candidate_goals(nxt, share - len(found), tries, self.collision_margin, self.base_clearance)[0]
            if bound is not None and found:
                best = min(best, bound[k] + min(travel(prev_req, prev[k], nxt, qb) for qb in found))
            by_world[int(k)] = found
        if first is None:
            return None, [], [], {}
        pooled = [into_limits(first.problem.akr, q) for found in by_world.values() for q in found]  # one heading window
        return first, downsample(pooled, first.problem.akr.base_dofs, self.clusters, first.rng), pooled, by_world

    def select_goals(self, request: GoalRequest) -> GoalSelection:
        first, report, known = self._layer(request)
        info = {"layers": 1, "sampling": report.describe(), "known": known}
        if not first:
            return GoalSelection((), info, why_none=report.describe())
        if self.order == "random":  # no ranking at all: what refinement is measured against
            shuffled = request.rng.permutation(len(first))
            return GoalSelection(tuple(first[k] for k in shuffled), info)
        chains = _Chains(request, first)
        sampled: list[np.ndarray] = []  # the next action's goals, every world
        by_world: dict[int, list[np.ndarray]] = {}  # ... and by the world of each of ``first``
        for depth in range(self.window):
            prev_req, prev = chains.last
            if prev_req.next_request is None or request.deadline.expired():
                break
            last = depth == self.window - 1
            nxt, configs, found, worlds = self._pooled_layer(prev_req, prev, chains.cost if last else None)
            if nxt is None:
                break
            if depth == 0:
                sampled, by_world = found, worlds
            if not configs or not chains.extend(nxt, configs):
                break  # nothing to learn from further ahead, or no feasible continuation
        ranking = chains.ranking()
        handed = sampled if self.reuse else by_world.get(int(ranking[0]), [])
        return GoalSelection(tuple(first[k] for k in ranking), {**info, "layers": chains.layers},
                             next_goals=tuple(handed))


class _Chains:
    """Dynamic programming over the layers of key configurations: the cost of the best
    feasible chain (travel from the request's origin, consecutive bases connected on the
    grid) ending at each configuration of the last layer, and the way back to the first."""

    def __init__(self, request: GoalRequest, first: list[np.ndarray]):
        self.first = first
        self.last = (request, first)
        self.cost = np.array([travel(request, request.origin, request, q) for q in first])
        self.back: list[list[int]] = []
        self.layers = 1

    def extend(self, req_b: GoalRequest, qb_list: list[np.ndarray]) -> bool:
        """Adds a layer; False (and the layers stay as they were) when no chain reaches it."""
        req_a, qa_list = self.last
        grid, base = req_b.problem.scene.grid, req_b.problem.akr.base_dofs[:2]
        new_cost, new_back = [], []
        for qb in qb_list:
            best, arg = np.inf, -1
            for j, qa in enumerate(qa_list):
                if not np.isfinite(self.cost[j]):
                    continue
                a_base = qa[req_a.problem.akr.base_dofs[:2]]
                if grid is not None and not grid.reachable(a_base, qb[base]):
                    continue
                c = self.cost[j] + travel(req_a, qa, req_b, qb)
                if c < best:
                    best, arg = c, j
            new_cost.append(best)
            new_back.append(arg)
        if not np.any(np.isfinite(new_cost)):
            return False
        self.cost, self.last, self.layers = np.array(new_cost), (req_b, qb_list), self.layers + 1
        self.back.append(new_back)
        return True

    def ranking(self) -> np.ndarray:
        """The first layer's configurations ordered by the best chain through each."""
        best_first = np.full(len(self.first), np.inf)
        for end, c in enumerate(self.cost):
            k = end
            for b in reversed(self.back):
                k = b[k]
            if k >= 0:
                best_first[k] = min(best_first[k], c)
        return np.argsort(best_first, kind="stable")
