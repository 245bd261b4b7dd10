"""Whether an imported VR recording is good, seen at once: its cut drawn over the file's frames beside
its 3-D path, augmentation attempts at the training settings and what each did, and how much of
the start and goal area the kept attempts cover (scripts/import_recording.py prints and draws them).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are written to files, never shown
import matplotlib.pyplot as plt
import numpy as np
import torch

from torchrl_demoaug.demos.augment import DemoAugmenter, augmenter_for
from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.tracking import Tracking
from torchrl_demoaug.demos.vr_reader import MAX_FINGER, read_vr_frames, vr_to_sim
from torchrl_demoaug.envs.layout import ee_position

PATHS_DRAWN = 40  # hand paths drawn per kind (kept, failed) in the attempts figure
COVERAGE_CELL = 0.03  # metres: the grid of the coverage maps


def augment_attempts(demo: Demonstration, cfg) -> tuple[DemoAugmenter, dict]:
    """``cfg.attempts`` augmentation attempts at the training settings (64 worlds), and what each
    did: ``starts``, ``goals [A, n_obj, 3]``, ``hand [A, T+1, 3]``, ``success [A]``, ``reasons [A]``."""
    parts: dict[str, list] = {"starts": [], "goals": [], "hand": [], "success": [], "reasons": []}
    n_objects = len(demo.object_starts)

    def keep(episodes, success) -> None:
        parts["starts"].append(episodes["achieved_goal"][:, 0].numpy().reshape(-1, n_objects, 3))
        parts["goals"].append(episodes["desired_goal"][:, 0].numpy().reshape(-1, n_objects, 3))
        hand = torch.cat([episodes["observation"][:, :1], episodes["next", "observation"]], dim=1)
        parts["hand"].append(ee_position(hand.numpy()))
        parts["success"].append(success)
        parts["reasons"].append(augmenter.batch_reasons)

    with augmenter_for(demo, num_worlds=64, seed=cfg.seed, gripper_action_scale=cfg.gripper_action_scale,
                       noise=NoiseRanges(process=cfg.noise_process), tracking=Tracking.from_config(cfg.tracking),
                       redraw_solved_starts=cfg.redraw_solved_starts, retries=cfg.retries) as augmenter:
        augmenter.attempt(cfg.attempts, keep)
    return augmenter, {key: np.concatenate(value) for key, value in parts.items()}


def coverage(points: np.ndarray, kept: np.ndarray, cell: float = COVERAGE_CELL) -> tuple[int, int]:
    """(cells with a kept attempt, cells with any attempt) of a ``cell``-metre grid over ``points [A, 2]``."""
    cells = np.floor(points / cell).astype(np.int64)
    reached = {tuple(c) for c in cells}
    return len({tuple(c) for c in cells[kept]}), len(reached)


def plot_attempts(demo: Demonstration, attempts: dict, out: Path) -> list[str]:
    """The hands' paths of kept and failed attempts apart (top view), and where the kept ones
    started and ended (each block's start, block 0's goal) beside the failed ones, by reason.
    Returns one coverage line per map."""
    kept, reasons = attempts["success"], attempts["reasons"]
    maps = [(f"block {k} start", attempts["starts"][:, k, :2]) for k in range(len(demo.object_starts))]
    maps.append(("block 0 goal", attempts["goals"][:, 0, :2]))
    fig, axes = plt.subplots(1, 1 + len(maps), figsize=(5 * (1 + len(maps)), 5))
    ax = axes[0]
    for i in np.flatnonzero(~kept)[:PATHS_DRAWN]:
        ax.plot(*attempts["hand"][i, :, :2].T, color="tab:red", lw=0.6, alpha=0.6)
    for i in np.flatnonzero(kept)[:PATHS_DRAWN]:
        ax.plot(*attempts["hand"][i, :, :2].T, color="tab:green", lw=0.6, alpha=0.6)
    ax.set_title(f"hand paths: kept (green) and failed (red), up to {PATHS_DRAWN} each")
    lines = []
    for ax, (label, points) in zip(axes[1:], maps, strict=True):
        ax.scatter(*points[kept].T, s=8, color="tab:green", label=f"kept ({kept.sum()})")
        for reason in sorted(set(reasons[~kept])):
            where = reasons == reason
            ax.scatter(*points[where].T, s=14, marker="x", label=f"{reason} ({where.sum()})")
        hit, reached = coverage(points, kept)
        lines.append(f"{label}: kept attempts in {hit} of the {reached} {COVERAGE_CELL * 100:.0f} cm cells the attempts reached")
        ax.set_title(f"{label}: kept in {hit} of {reached} cells")
        ax.legend(fontsize=7)
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return lines


def plot_cut(path: Path, demo: Demonstration, out: Path) -> None:
    """Position and width over the file's frames (kept part shaded, events marked) beside the 3-D path."""
    rows = read_vr_frames(path)
    s = demo.source
    xyz = vr_to_sim(rows[:, :3]) + [0.0, 0.0, s["z_offset"]]
    width = 2.0 * np.clip(rows[:, 3], 0.0, MAX_FINGER)
    frames = np.arange(len(rows))
    fig = plt.figure(figsize=(14, 5.5))
    ax = fig.add_subplot(1, 2, 1)
    for k, (label, color) in enumerate((("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green"))):
        ax.plot(frames, xyz[:, k], color=color, label=f"hand {label} [m]")
    ax.plot(frames, width, color="k", lw=1.5, label="gripper width [m]")
    ax.axvspan(s["trim_start"], s["trim_end"], color="0.9", zorder=0, label="kept")
    for name, frame in s["segment_frames"].items():
        ax.axvline(frame, color="tab:red", lw=1.5, label=f"segment {name}")
    for name, frame in s.get("cut_events", {}).items():
        ax.axvline(frame, color="0.5", ls=":", lw=1)
        ax.text(frame, ax.get_ylim()[1], name, rotation=90, va="top", ha="right", fontsize=7, color="0.3")
    ax.set_xlabel("frame of the file")
    ax.set_title(f"{path.name}: cut {s['cut']}, frames {s['trim_start']}-{s['trim_end']}, z offset {s['z_offset']:+.3f} m")
    ax.legend(fontsize=7, loc="lower left")

    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    kept = slice(s["trim_start"], s["trim_end"] + 1)
    ax3.plot(*xyz.T, color="0.8", lw=0.8, label="cut away")
    ax3.plot(*xyz[kept].T, color="0.3", lw=1.2, label="kept")
    closed = width[kept] < 0.04
    ax3.scatter(*xyz[kept][closed].T, s=3, color="tab:red", label="gripper closed")
    ax3.scatter(*demo.object_starts.T, marker="s", s=60, color="tab:blue", label="block starts")
    ax3.scatter(*demo.goals.T, marker="*", s=120, color="tab:green", label="goals")
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
