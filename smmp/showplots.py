"""``smmp show --plots``: joint trajectories over time and the minimum clearance over time.

Both use the timed trajectories of :mod:`smmp.export` (robot time, as the 3D replay).
Clearance is the smallest signed distance over the collision pairs of the action's own
compiled AKR (``smmp.kinematics.collision.pair_distances``, coal), so it measures exactly
the pairs the validator checks, with the same allowed-collision exemptions; zero is contact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from smmp.kinematics.collision import pair_distances
from smmp.plots import _plt, save_figure

CLEARANCE_DT = 0.05  # s between clearance samples


def clearance(compiled, positions: np.ndarray) -> tuple[np.ndarray, list[tuple[str, str]]]:
    """Minimum signed distance over all collision pairs at each configuration, and that pair."""
    dmin, pairs = [], []
    for q in positions:
        res = pair_distances(compiled, q)
        if len(res.distance) == 0:
            dmin.append(np.inf)
            pairs.append(("", ""))
            continue
        k = int(np.argmin(res.distance))
        dmin.append(float(res.distance[k]))
        pairs.append(compiled.pair_names[int(res.pair_ids[k])])
    return np.array(dmin), pairs


def _subsample(times: np.ndarray, dt: float) -> np.ndarray:
    """Indices of samples about ``dt`` apart, first and last included."""
    step = max(1, int(round(dt / max(float(np.median(np.diff(times))) if len(times) > 1 else dt, 1e-9))))
    idx = np.arange(0, len(times), step)
    return np.unique(np.append(idx, len(times) - 1))


def plots(problem, result: dict, out_base: Path, where: str = "result") -> list[Path]:
    """Write ``<base>_joints.{png,pdf}`` and ``<base>_clearance.{png,pdf}``."""
    from smmp.export import timed_steps
    from smmp.viewer3d import COLOURS

    plt = _plt()
    steps = timed_steps(problem, result, where=where, failed=True)
    out_base = Path(out_base)
    n = max(1, len(steps))
    fig, axes = plt.subplots(n, 2, figsize=(11, 2.6 * n), squeeze=False)
    for row, t in zip(axes, steps):
        tt = t.timed
        for j, name in enumerate(tt.joint_names):
            row[0].plot(tt.times, tt.positions[:, j], lw=1, label=name)
            row[1].plot(tt.times, np.abs(tt.velocities[:, j]) / t.velocity[j], lw=1, label=name)
        row[0].set_title(f"{t.step.action}: positions", fontsize=9)
        row[1].set_title(f"{t.step.action}: |velocity| / limit", fontsize=9)
        row[0].set_ylabel("rad or m")
        row[1].set_ylim(0, 1.05)
        for ax in row:
            ax.set_xlabel("time in action (s)")
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=6, ncol=2, loc="best")
    paths = save_figure(fig, out_base.with_name(out_base.name + "_joints"))

    fig, ax = plt.subplots(figsize=(9, 3.5))
    start, worst = 0.0, None
    for t in steps:
        tt = t.timed
        idx = _subsample(tt.times, CLEARANCE_DT)
        d, pairs = clearance(t.step.compiled, tt.positions[idx])
        ax.plot(start + tt.times[idx], d, color=COLOURS[t.step.index % len(COLOURS)], lw=1.5, label=t.step.action)
        k = int(np.argmin(d))
        if worst is None or d[k] < worst[1]:
            worst = (start + tt.times[idx][k], float(d[k]), pairs[k])
        start += tt.duration
    ax.axhline(0.0, color="k", lw=0.8)
    if steps:
        sd = steps[0].step.problem.safety_distance
        ax.axhline(sd, color="0.5", lw=0.8, ls="--", label=f"safety distance {sd:g} m")
    if worst is not None and np.isfinite(worst[1]):
        ax.plot(worst[0], worst[1], "v", color="k")
        ax.annotate(f"{worst[1] * 100:.1f} cm: {' vs '.join(worst[2])}", (worst[0], worst[1]), fontsize=7,
                    textcoords="offset points", xytext=(5, 8))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("minimum clearance (m)")
    ax.set_title(f"{result['problem']}: smallest signed distance over the validator's collision pairs", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    return paths + save_figure(fig, out_base.with_name(out_base.name + "_clearance"))
