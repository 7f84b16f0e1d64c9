"""Figures for benchmark results: success rates and effort/time distributions per method.

Matplotlib with the Agg backend, saved as PNG (for a look) and PDF (for a paper).
"""

from __future__ import annotations

from pathlib import Path

from smmp.metrics import cumulative_rates


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, out_base: Path, dpi: int = 130) -> list[Path]:
    """Save ``fig`` as ``out_base.png`` (to look at) and ``out_base.pdf`` (for a paper), then close it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    paths = [out_base.with_suffix(f".{ext}") for ext in ("png", "pdf")]
    for p in paths:
        fig.savefig(p, dpi=dpi)
    plt.close(fig)
    return paths


def comparison_figure(rows: list[dict], out_base: Path) -> list[Path]:
    """The paper's comparison figure: success rate, base effort, arm effort, planning time."""
    plt = _plt()
    problems = sorted({r["problem"] for r in rows})
    methods = sorted({r["method"] for r in rows})
    metrics = [("success", "success rate (%)"), ("base_effort_m", "base effort (m)"),
               ("arm_effort_rad", "arm effort (rad)"), ("planning_time_s", "planning time (s)")]
    fig, axes = plt.subplots(len(problems), 4, figsize=(15, 3.2 * len(problems)), squeeze=False)
    for i, problem in enumerate(problems):
        for j, (key, label) in enumerate(metrics):
            ax = axes[i][j]
            if key == "success":
                rates = []
                for m in methods:
                    rs = [r for r in rows if r["problem"] == problem and r["method"] == m]
                    rates.append(100.0 * sum(r["success"] for r in rs) / len(rs) if rs else 0.0)
                ax.bar(range(len(methods)), rates, color="tab:blue")
                ax.set_ylim(0, 100)
            else:
                data = [[r[key] for r in rows if r["problem"] == problem and r["method"] == m and
                         (r["success"] or key == "planning_time_s")] for m in methods]
                ax.boxplot([d if d else [float("nan")] for d in data], positions=range(len(methods)))
            ax.set_xticks(range(len(methods)))
            ax.set_xticklabels(methods, rotation=20, ha="right", fontsize=8)
            ax.set_title(f"{problem}: {label}", fontsize=9)
    return save_figure(fig, out_base)


#: one marker per line, drawn smaller for each later line, so lines that coincide (two
#: settings with the same cumulative success) stay visible one inside the other
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def cumulative_success_figure(rows: list[dict], out_base: Path) -> list[Path]:
    """Cumulative success rate after each step of sequential tasks (one line per method)."""
    plt = _plt()
    rates = cumulative_rates(rows)
    problems = sorted({p for p, _ in rates}) or sorted({r["problem"] for r in rows})
    fig, axes = plt.subplots(1, len(problems), figsize=(5 * len(problems), 3.2), squeeze=False)
    for ax, problem in zip(axes[0], problems):
        methods = [m for p, m in rates if p == problem]
        for k, method in enumerate(methods):
            line = rates[(problem, method)]
            ax.plot(range(1, len(line) + 1), line, marker=MARKERS[k % len(MARKERS)],
                    markersize=max(3.0, 9.0 - 1.5 * k), fillstyle="none" if k % 2 else "full", label=method)
            ax.set_xticks(range(1, len(line) + 1))
        ax.set_ylim(0, 105)
        ax.set_xlabel("step")
        ax.set_ylabel("cumulative success (%)")
        ax.set_title(problem, fontsize=9)
        if methods:
            ax.legend(fontsize=7)
    return save_figure(fig, out_base)
