"""The learning-curve figure: per experiment, the seed mean of a success rate with a one-std band,
and optionally another code's curve drawn dashed as far as the runs go.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are written to files, never shown
import matplotlib.pyplot as plt
import numpy as np

X_LABELS = {"epoch": "epoch", "episodes": "episodes", "env_steps": "env steps", "wall_clock_s": "wall clock (s)",
            "wall_clock_with_buffer_s": "wall clock with the demo buffer (s)"}
Y_LABELS = {
    "eval_success": "success rate (deterministic policy)",
    "train_success": "success rate (training episodes, with exploration)",
}


def draw_mean_and_band(ax, x, mean, std, label: str, line: str = "-", color=None, alpha: float = 0.2) -> None:
    """The seed mean, and a one-std band clipped to the [0, 1] a success rate lives in."""
    # A run stopped after its first evaluation is one point: a marker, since a line of one point draws nothing.
    drawn = ax.plot(x, mean, line, color=color, label=label, marker="o" if len(x) == 1 else None)[0]
    ax.fill_between(x, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), color=drawn.get_color(), alpha=alpha)


CURVE_COLORS = plt.get_cmap("tab10").colors
CURVE_LINES = ("-", "-.", ":")  # "--" is the reference's


def curve_style(index: int) -> tuple[str, tuple]:
    """(line, colour) of the index-th curve: the ten colours, then again with another line, so no two curves look alike."""
    return CURVE_LINES[index // len(CURVE_COLORS) % len(CURVE_LINES)], CURVE_COLORS[index % len(CURVE_COLORS)]


def seed_count(n: int) -> str:
    return f"{n} seed" if n == 1 else f"{n} seeds"


def plot(runs, x_key: str, y_key: str, out: Path, title: str, reference=None, reference_label: str = "",
         log_x: bool = False):
    """Draw the curves, save them to `out`, and return the figure."""
    fig, ax = plt.subplots(figsize=(6, 4))
    x_end = 0.0
    for index, (name, seeds) in enumerate(sorted(runs.items())):
        n = min(len(s["epoch"]) for s in seeds)
        x = np.mean([s[x_key][:n] for s in seeds], axis=0)
        x_end = max(x_end, x[-1])
        success = np.stack([s[y_key][:n] for s in seeds])
        draw_mean_and_band(ax, x, success.mean(0), success.std(0), f"{name} ({seed_count(len(seeds))})",
                           *curve_style(index))
    if reference is not None:
        # Up to the first reference point past the runs' end, so the line reaches the edge.
        n = int(np.searchsorted(reference[x_key], x_end)) + 1
        draw_mean_and_band(ax, reference[x_key][:n], reference["mean"][:n], reference["std"][:n],
                           f"{reference_label} ({seed_count(reference['seeds'])})", line="--", color="k", alpha=0.1)
        ax.set_xlim(right=x_end)
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(X_LABELS[x_key])
    ax.set_ylabel(Y_LABELS[y_key])
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    # Learning curves rise to the right: keep the top left free, or, on a log axis where the
    # fast runs end top left, the bottom right. Past five curves the legend would hide one: beside the axes.
    if len(runs) + (reference is not None) > 5:
        fig.set_size_inches(8.5, 4)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    else:
        ax.legend(loc="lower right" if log_x else "upper left", fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    return fig
