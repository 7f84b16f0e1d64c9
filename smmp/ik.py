"""Numerical IK on the AKR and the goal-configuration sampler (paper Alg. 3).

``solve_ik`` minimises ``||h_chain(q)||^2 + ||f_task(q) - g||^2`` within joint limits by
damped least squares. ``sample_goal_configurations`` runs it from seeded random starts
and keeps the in-limit, in-tolerance, collision-free solutions; plan refinement, the
baselines and single-action goal selection all draw their goals from it.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Iterator, Mapping

import numpy as np

from smmp import angles
from smmp.goals import goal_reached, task_terms_many, within_tolerance
from smmp.kinematics.collision import close_pairs, distance_rows_many
from smmp.motion import Deadline, TaskGoal


@dataclass(frozen=True)
class IKSettings:
    max_iterations: int = 80
    damping: float = 1e-4
    step_limit: float = 0.4  # max-abs joint change per iteration (rad or m)
    chain_tol: float = 1e-3  # below the validator's tolerance, so goals validate
    goal_margin: float = 0.5  # solutions must reach the goal within this fraction of its tolerance
    collision_weight: float = 1.0  # of the hinge rows pushing close pairs apart
    stall_iterations: int = 12  # give up after this many iterations without 1% progress


def _tight(goal: TaskGoal, margin: float) -> TaskGoal:
    import dataclasses

    changes = {"tolerance": goal.tolerance * margin}
    if hasattr(goal, "angle_tolerance"):
        changes["angle_tolerance"] = goal.angle_tolerance * margin
    return dataclasses.replace(goal, **changes)


def solve_ik(akr, goal: TaskGoal, q0: np.ndarray, settings: IKSettings = IKSettings(),
             active: np.ndarray | None = None, collision_margin: float | None = None,
             resting: tuple[int, ...] = ()) -> tuple[np.ndarray, bool]:
    """Damped least squares from ``q0``; ``active`` masks the joints IK may move.

    With ``collision_margin``, pairs closer than it join the least-squares problem as
    hinge rows pushing them apart (weight ``collision_weight``); a solution must then be
    clear of every pair by the margin as well — but ``resting`` pairs (a placed object on
    its support) by 0 only. The base's pairs with static obstacles are pushed apart from
    the first iteration, every other pair only near a solution (once the goal is reached
    in collision): left to the end, a base pulled into a table stayed there, while the
    arm could have reached the goal from beside it (over four kitchen_drawer plans, 633 of
    786 seeds reached the goal with the base against a table and 84 of them got out; with
    the base kept out, 442 seeds gave as many goals). So a seed must start where its base can
    end: :func:`smmp.orchestrator.action_request` seeds only base poses the grid reaches.
    :func:`solve_ik_stream` with one seed.
    """
    for _, q, ok in solve_ik_stream(akr, goal, iter([q0]), 1, settings, active, collision_margin, resting):
        return q, ok
    raise AssertionError("unreachable: one seed gives one result")


#: how far past its margin the IK pushes a pair (m): a pair pushed out to exactly its margin
#: is clear to the exact distance but not always to coal's margin test, which the solution
#: is judged by (:func:`_clear`), within its own tolerance
CLEARANCE_SLACK = 1e-5


def solve_ik_stream(akr, goal: TaskGoal, seeds: Iterator[np.ndarray], width: int,
                    settings: IKSettings = IKSettings(), active: np.ndarray | None = None,
                    collision_margin: float | None = None,
                    resting: tuple[int, ...] = ()) -> Iterator[tuple[int, np.ndarray, bool]]:
    """:func:`solve_ik` from each of ``seeds``, ``width`` of them at a time: yields
    ``(k, q, ok)`` as the k-th seed (from 0) finishes, each as if solved alone (up to round-off); a
    finished seed's place is taken by the next one, drawn only then. Stop iterating to stop.

    Why several at once: one iteration of one seed is a few microseconds of pinocchio and
    coal but about a hundred of numpy overhead (the collision broad phase, the step's
    solve), paid once per iteration for all the seeds in flight. Each step is the damped
    least-squares step in its primal form, ``(J^T J + λI)^{-1} J^T r`` (equal to
    ``J^T (J J^T + λI)^{-1} r``), so that seeds with different numbers of collision rows
    share one stacked solve of the size of the active joints.
    """
    c = akr.compiled
    margins = None
    if collision_margin is not None:
        margins = np.full(len(c.pair_names), float(collision_margin) + CLEARANCE_SLACK)
        margins[list(resting)] = 0.0  # a placed object touches its support: no slack there
    flight = _Flight(akr, goal, settings, active, collision_margin, margins, bool(resting))
    drawn = 0
    while True:
        while len(flight) < width:
            q0 = next(seeds, None)
            if q0 is None:
                break
            flight.add(drawn, q0)
            drawn += 1
        if not len(flight):
            return
        yield from flight.iterate()


#: a seed whose iterate returns to within this fraction of its last step of where it was
#: two iterations before is caught in a cycle and stops (:meth:`_Flight._cycling`)
CYCLE_RETURN = 0.01


class _Flight:
    """The IK seeds in flight and their state, one row each (see :func:`solve_ik_stream`)."""

    def __init__(self, akr, goal, settings: IKSettings, active, margin: float | None, margins, relaxed: bool):
        c = akr.compiled
        self.akr, self.goal, self.settings = akr, goal, settings
        self.margin, self.margins, self.relaxed = margin, margins, relaxed
        self.tight = _tight(goal, settings.goal_margin)
        self.base_pairs = c.static_pair_mask({akr.base_link})
        self.heading, self.lo, self.hi = _full_turn_heading(akr), c.lower, c.upper
        self.cols = np.flatnonzero(np.ones(c.nq, bool) if active is None else np.asarray(active, bool))
        self.damping = settings.damping * np.eye(len(self.cols))
        self.tag = np.zeros(0, dtype=int)
        self.Q = np.zeros((0, c.nq))
        self.best, self.since = np.zeros(0), np.zeros(0, dtype=int)
        self.avoiding, self.iterations = np.zeros(0, bool), np.zeros(0, dtype=int)
        self.last, self.before_last = np.zeros((0, c.nq)), np.zeros((0, c.nq))  # see _cycling

    def __len__(self) -> int:
        return len(self.tag)

    def add(self, tag: int, q0) -> None:
        q = _into(np.array(q0, dtype=float).reshape(1, -1), self.heading, self.lo, self.hi)
        self.tag = np.append(self.tag, tag)
        self.Q = np.vstack([self.Q, q])
        self.best, self.since = np.append(self.best, np.inf), np.append(self.since, 0)
        self.avoiding, self.iterations = np.append(self.avoiding, False), np.append(self.iterations, 0)
        unknown = np.full_like(q, np.nan)  # no iterate yet: compares as no cycle
        self.last, self.before_last = np.vstack([self.last, unknown]), np.vstack([self.before_last, unknown])

    def _keep(self, keep: np.ndarray) -> None:
        self.tag, self.Q, self.best = self.tag[keep], self.Q[keep], self.best[keep]
        self.since, self.avoiding, self.iterations = self.since[keep], self.avoiding[keep], self.iterations[keep]
        self.last, self.before_last = self.last[keep], self.before_last[keep]

    def iterate(self) -> list[tuple[int, np.ndarray, bool]]:
        """One iteration of every seed in flight; the seeds it finishes, in flight order."""
        s, akr, Q = self.settings, self.akr, self.Q
        cycling = self._cycling()
        R, J, errors = _stacked_many(akr, Q, self.goal)
        norm = np.linalg.norm(R, axis=1)
        progress = norm < 0.99 * self.best
        self.best[progress] = norm[progress]
        self.since = np.where(progress, 0, self.since + 1)
        # no progress (a local minimum away from the goal), or caught between two points
        stalled = (self.since >= s.stall_iterations) | cycling
        # once per iteration (q is the same below), the chain part from the residual at hand
        converged = ~stalled & (np.abs(R[:, : akr.chain_dim]).max(axis=1, initial=0.0) <= s.chain_tol)
        converged &= within_tolerance(self.tight, errors)
        cols = self.cols
        Ja = J[:, :, cols]
        A = np.einsum("ski,skj->sij", Ja, Ja) + self.damping
        g = np.einsum("ski,sk->si", Ja, R)
        clear = np.ones(len(Q), bool)
        if self.margin is not None:
            near = ~stalled & (self.avoiding | converged)
            self.avoiding |= near
            sel = np.flatnonzero(~stalled)
            if len(sel):  # the base against the static scene all the way, every pair near a solution
                among = np.where(near[sel, None], True, self.base_pairs)
                d, Jd, ids, rows = distance_rows_many(akr.compiled, Q[sel], self.margin + CLEARANCE_SLACK, among)
                close = d < self.margins[ids]
                if np.any(close):
                    who = sel[rows[close]]
                    clear[who] = False
                    w = s.collision_weight
                    Jc = w * Jd[close][:, cols]
                    rc = w * (d[close] - self.margins[ids[close]])
                    np.add.at(A, who, Jc[:, :, None] * Jc[:, None, :])
                    np.add.at(g, who, Jc * rc[:, None])
        self.iterations += 1
        solved = clear & converged
        step = ~(stalled | solved)  # the last iteration steps too: its result is judged as it stands
        finished = ~step | (self.iterations >= s.max_iterations)
        if np.any(step):
            dq = -np.linalg.solve(A[step], g[step][..., None])[..., 0]
            dq *= np.minimum(1.0, s.step_limit / np.maximum(1e-12, np.abs(dq).max(axis=1)))[:, None]
            moved = Q[step]
            moved[:, cols] += dq
            Q[step] = _into(moved, self.heading, self.lo, self.hi)  # a full-turn heading wraps round; the rest clips
        done = []
        for k in np.flatnonzero(finished):
            q = Q[k].copy()
            done.append((int(self.tag[k]), q, bool(solved[k]) or self._last_chance(q)))
        if done:
            self._keep(~finished)
        return done

    def _cycling(self) -> np.ndarray:
        """(seeds,) bool: the seeds back where they were two iterations ago (within
        :data:`CYCLE_RETURN` of their last step), and so caught between two points for
        good (the iteration is a function of the configuration); remembers the iterates.

        Over ten kitchen_drawer plans, 196 of the 374 seeds that failed did this, most
        with the base against a table corner turned by the full step limit one way and then
        the other (which corner is nearest flips with the turn), until no progress for
        ``stall_iterations`` ended them: 22 % of all iterations came after such a return.
        2 of the 229 seeds that succeeded had come back so close and got out later."""
        Q = self.Q
        cycling = np.abs(Q - self.before_last).max(axis=1) < CYCLE_RETURN * np.abs(Q - self.last).max(axis=1)
        self.before_last, self.last = self.last, Q.copy()
        return cycling

    def _last_chance(self, q: np.ndarray) -> bool:
        """A seed that stopped without a solution: its last configuration decides."""
        if self.margin is not None and not _clear(self.akr, q, self.margin, self.margins, self.relaxed):
            return False
        return _converged(self.akr, q, self.tight, self.settings)


def _stacked_many(akr, Q: np.ndarray, goal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The chain residual above the task residual at every row of ``Q`` (m >= 1), with their
    Jacobians, (m, k) and (m, k, nq), and the goal errors (m, 2) (IK's hot path)."""
    r, Jt, errors = task_terms_many(akr, Q, goal)
    chain = akr.chain_dim
    if not chain:
        return r, Jt, errors
    rc, Jc = akr.chain_terms_many(Q)
    return np.concatenate([rc, r], axis=1), np.concatenate([Jc, Jt], axis=1), errors


def into_limits(akr, q) -> np.ndarray:
    """``q`` within the joint limits: the base's heading turned by whole turns into its
    limits when they span a full turn (``smmp.actions.heading_window``), every joint clipped."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    return _into(np.asarray(q, dtype=float).copy(), _full_turn_heading(akr), lo, hi)


def _full_turn_heading(akr) -> int | None:
    """Index of the base heading when its limits span a full turn (it wraps), else None."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    k = akr.base_dof("base_yaw")
    return k if k is not None and hi[k] - lo[k] >= 2 * np.pi - 1e-9 else None


def _into(q: np.ndarray, heading: int | None, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """:func:`into_limits` in place (one configuration, or one per row), the wrapping
    heading's index found once by the caller."""
    if heading is not None:
        q[..., heading] = lo[heading] + np.mod(q[..., heading] - lo[heading], 2 * np.pi)
    np.clip(q, lo, hi, out=q)
    return q


def _clear(akr, q, margin: float, margins: np.ndarray, relaxed: bool) -> bool:
    """Every pair at least its own margin away (``margins``: per pair, at most ``margin``;
    without ``relaxed`` pairs, all equal to it: coal's own margin test decides)."""
    if not akr.compiled.in_collision(q, margin):
        return True
    if not relaxed:
        return False
    res = close_pairs(akr.compiled, q, margin)
    return not np.any(res.distance < margins[res.pair_ids])


def _converged(akr, q, goal, settings) -> bool:
    if akr.chain_dim > 0 and np.max(np.abs(akr.chain_residual(q))) > settings.chain_tol:
        return False
    return goal_reached(akr, q, goal)


#: base poses drawn at once by :func:`base_seeder` (one vectorised footprint test each)
SEED_BLOCK = 16


def base_seeder(akr, q_ref: np.ndarray, target_xy, reach: tuple[float, float],
                fixed: dict[int, float] | None = None,
                free_pose: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                arm_spread: float | None = 0.3, tries: int = 100,
                near: tuple[float, float, float] | None = None,
                near_spread: tuple[float, float] = (0.3, 0.6),
                arm_uniform: float = 0.5) -> Callable[[np.random.Generator], np.ndarray]:
    """IK seeds: the base uniformly in an annulus around ``target_xy`` facing anywhere (a
    floating base at any height within its limits, level), or (half of the seeds, when
    ``near`` is given) normally spread around the base pose ``near``; in either case a pose
    ``free_pose`` accepts, when given: it maps base positions (k, 2) and headings (k,) to a
    (k,) bool (``BaseFootprint.free_poses``). Poses are drawn :data:`SEED_BLOCK` at a time
    and tested at once, up to ``tries`` draws, and the free ones are the next seeds' poses
    in the order drawn (the test is most of a seed's cost: on the drawer, keeping only the
    first free pose of each block had cost 0.6 ms a seed).

    ``near`` counts only where ``free_pose`` accepts it. A drawer pulled out 0.6 m in a
    1.25 m aisle would carry the base into the table behind it; the free poses around
    that pose line the table, and IK from them ended with the base in it: over ten
    kitchen_drawer plans, 320 of the opening's 662 seeds, most 0.2-0.27 m deep, and 128
    goals. So the seeds are then all drawn in the annulus: 137 of 451 in the table, 124 goals.

    The arm: for a share ``arm_uniform`` of the seeds uniform over its range (within
    [−π, π]), so that every IK branch (shoulder left or right, elbow up or down, wrist
    flipped) and targets far from the home pose (a handle at 0.3 m) are reached; the others
    at ``q_ref`` plus normal noise of ``arm_spread`` rad (uniform for all when None);
    ``fixed`` joints (index -> value) set."""
    lo, hi = akr.compiled.lower, akr.compiled.upper
    bx, by = akr.base_dofs[0], akr.base_dofs[1]
    byaw, bz = akr.base_dof("base_yaw"), akr.base_dof("base_z")
    arm = np.asarray(akr.arm_dofs)
    fixed = dict(fixed or {})
    target = np.asarray(target_xy, dtype=float)
    if near is not None and free_pose is not None and not free_pose(np.array([near[:2]]), np.array([near[2]]))[0]:
        near = None  # a pose the base cannot end at: its free neighbours line the obstacle

    def draw(rng: np.random.Generator, k: int) -> tuple[np.ndarray, np.ndarray]:
        """``k`` base poses: positions (k, 2) and headings (k,)."""
        xy, yaw = np.empty((k, 2)), np.empty(k)
        around = rng.random(k) < 0.5 if near is not None else np.zeros(k, bool)
        n = int(around.sum())
        if n:  # around the carried-along base pose
            xy[around] = np.asarray(near[:2]) + rng.normal(0.0, near_spread[0], (n, 2))
            yaw[around] = angles.wrap(near[2] + rng.normal(0.0, near_spread[1], n))
        r, a = rng.uniform(*reach, k - n), rng.uniform(-np.pi, np.pi, k - n)
        xy[~around] = target + r[:, None] * np.stack([np.cos(a), np.sin(a)], 1)
        yaw[~around] = rng.uniform(-np.pi, np.pi, k - n)
        return xy, yaw

    drawn: dict = {"rng": None, "free": []}  # the generator of the last block, its free poses not used yet

    def base_pose(rng: np.random.Generator) -> tuple[np.ndarray, float]:
        if free_pose is None:
            xy, yaw = draw(rng, 1)
            return xy[0], float(yaw[0])
        if drawn["rng"] is not rng:
            drawn.update(rng=rng, free=[])
        if drawn["free"]:
            return drawn["free"].pop()
        for start in range(0, tries, SEED_BLOCK):
            xy, yaw = draw(rng, min(SEED_BLOCK, tries - start))
            free = np.flatnonzero(free_pose(xy, yaw))
            if len(free):
                drawn["free"] = [(xy[k], float(yaw[k])) for k in free[:0:-1]]  # the rest, next first
                return xy[free[0]], float(yaw[free[0]])
        return xy[-1], float(yaw[-1])  # none free: the last draw

    def seed(rng: np.random.Generator) -> np.ndarray:
        q = np.array(q_ref, dtype=float)
        (q[bx], q[by]), yaw = base_pose(rng)
        if byaw is not None:
            q[byaw] = yaw
        if bz is not None:  # a floating base: any height of its flight envelope
            q[bz] = rng.uniform(lo[bz], hi[bz])
        if arm_spread is None or rng.random() < arm_uniform:
            q[arm] = rng.uniform(np.maximum(lo[arm], -np.pi), np.minimum(hi[arm], np.pi))
        else:
            q[arm] = np.clip(q_ref[arm] + rng.normal(0.0, arm_spread, len(arm)), lo[arm], hi[arm])
        for i, v in fixed.items():
            q[i] = v
        return q

    return seed


@dataclass(frozen=True)
class GoalSampling:
    """What goal sampling found and why the other tries gave nothing, by cause:
    ``did not converge``, ``collided with NAME`` (the pair's other side), or a cause the
    caller's ``accept`` gave (``base unreachable``, ...)."""

    tries: int
    solutions: int
    causes: Mapping[str, int] = field(default_factory=dict)
    out_of_time: bool = False  # sampling stopped at the deadline

    def describe(self) -> str:
        """``300 tries: 212 did not converge, 61 collided (most with table_b), 27 base unreachable``."""
        collided = {k[len(COLLIDED):]: v for k, v in self.causes.items() if k.startswith(COLLIDED)}
        parts = [(v, k) for k, v in self.causes.items() if not k.startswith(COLLIDED)]
        if collided:
            most = max(collided, key=collided.get)
            parts.append((sum(collided.values()), f"collided (most with {most})"))
        text = ", ".join(f"{v} {k}" for v, k in sorted(parts, key=lambda p: -p[0]))
        return (f"{self.tries} tries, {self.solutions} goals" + (f": {text}" if text else "")
                + ("; stopped when the time budget ran out" if self.out_of_time else ""))


COLLIDED = "collided with "


def _failure_cause(akr, q, goal, settings: IKSettings, margin: float) -> str:
    """Why an IK solve failed: it did not reach the goal, or reached it in collision."""
    if not _converged(akr, q, _tight(goal, settings.goal_margin), settings):
        return "did not converge"
    pairs = akr.compiled.colliding_pairs(q, margin)
    if not pairs:
        return "did not converge"
    robot = set(akr.compiled.geom_owner) - set(akr.compiled.static_names)
    a, b = pairs[0]
    other = b if a in robot else a
    return COLLIDED + other.split("/")[0]


#: IK seeds in flight at once while sampling goals (:func:`solve_ik_stream`): the numpy
#: overhead of an iteration is shared by this many seeds, and at most this many
#: half-solved seeds are dropped when sampling stops
SEEDS_IN_FLIGHT = 8


def sample_goal_configurations(akr, goal: TaskGoal, seeder, rng: np.random.Generator, *,
                               max_solutions: int, max_tries: int, collision_margin: float = 0.0,
                               settings: IKSettings = IKSettings(), deadline: Deadline | None = None,
                               accept: Callable[[np.ndarray], str] | None = None,
                               enough: int = 0, patience: int = 0,
                               resting: tuple[int, ...] = ()) -> tuple[list[np.ndarray], GoalSampling]:
    """Collision-free goal configurations, at most ``max_solutions``, and a
    :class:`GoalSampling` report of why the other tries failed.

    ``accept(q)`` returns the empty string to keep a solution, else the cause it is
    rejected for. With ``patience``, sampling also stops after that many tries once
    ``enough`` solutions are found: where goals are rare, a few are worth more than the
    time to find many. The seeds are solved :data:`SEEDS_IN_FLIGHT` at a time and judged
    as they finish, so ``tries`` counts finished solves and the goals favour the seeds that
    converge fastest. Judging them in the order they were drawn instead (the goals one seed
    after another finds) waits on slow seeds while later ones are solved in vain: at the
    same success it was slower on the door, most generated families and the long-horizon
    scenes and as fast on the drawer (docs/benchmarks.md, "IK seeds eight at a time")."""
    out: list[np.ndarray] = []
    causes: Counter = Counter()
    tries, out_of_time = 0, False

    def seeds():
        for _ in range(max_tries):
            if deadline is not None and deadline.expired():
                return
            yield seeder(rng)

    def done() -> bool:
        return len(out) >= max_solutions or bool(patience and tries >= patience and len(out) >= max(1, enough))

    if max_solutions > 0:
        stream = solve_ik_stream(akr, goal, seeds(), SEEDS_IN_FLIGHT, settings,
                                 collision_margin=collision_margin, resting=resting)
        for _, q, ok in stream:
            tries += 1
            why = "" if ok else _failure_cause(akr, q, goal, settings, collision_margin)
            if not why and accept is not None:
                why = accept(q)
            if why:
                causes[why] += 1
            else:
                out.append(q)
            if done():
                break
            if deadline is not None and deadline.expired():
                break
        stream.close()
    out_of_time = not done() and tries < max_tries and deadline is not None and deadline.expired()
    return out, GoalSampling(tries, len(out), dict(causes), out_of_time)


def weighted_distance(q_from: np.ndarray, q_to: np.ndarray, weights: np.ndarray) -> float:
    return float(np.sum(weights * np.abs(np.asarray(q_to) - np.asarray(q_from))))
