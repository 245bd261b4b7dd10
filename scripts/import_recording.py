"""Import a new VR recording without knowing its cut, and see at once whether it is good.

    python scripts/import_recording.py my_recording.txt task=pick_and_place
    python scripts/import_recording.py push_try.txt task=push style=drag attempts=256
    python scripts/import_recording.py my_recording.txt task=stack trim_end=800

Prints the cut the importer chose (trim start and end, z offset, segment
frames) and why (the frames of the gripper events, distances and speeds),
writes ``<out_dir>/<stem>_cut.png`` (position and gripper width over the
frames with the cut and the segments marked, and the 3-D path) and the
cut demonstration ``<out_dir>/<stem>.jsonl`` (usable as demo.name= of
scripts/augment_demo.py), then runs ``attempts`` augmentation attempts at
the training settings and prints the success share. A recording that does
not do the task is refused with what is missing. Settings:
conf/import_recording.yaml, overridden as key=value after the file.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from omegaconf import OmegaConf

from torchrl_demoaug.demos.augment import DemoAugmenter
from torchrl_demoaug.demos.format import DemoFormatError, Demonstration
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.oculus import MAX_FINGER, auto_cut, import_oculus, read_vr_frames, vr_to_sim
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.tasks import make_task

CONF = Path(__file__).resolve().parents[1] / "conf" / "import_recording.yaml"


def success_share(demo: Demonstration, attempts: int, scale: float, process: str, seed: int) -> tuple[int, int]:
    """(successes, attempts) of the augmentation, measured as benchmarks/parity_checks.py does (64 worlds)."""
    sim = TaskSimulation(make_task(demo.task), num_worlds=64, seed=seed, gripper_action_scale=scale)
    augmenter = DemoAugmenter(sim, demo, NoiseRanges(process=process), seed=seed)
    while augmenter.attempts < attempts:
        augmenter.run_batch()
    sim.close()
    return augmenter.successes, augmenter.attempts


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


@one_line_errors
def main(argv: list[str]) -> int:
    if not argv or "=" in argv[0]:
        print(__doc__)
        return 2
    path = Path(argv[0])
    cfg = OmegaConf.merge(OmegaConf.load(CONF), OmegaConf.from_dotlist(argv[1:]))
    overrides = {k: cfg[k] for k in ("trim_start", "trim_end", "z_offset") if cfg[k] is not None}
    if cfg.segment_frames is not None:
        overrides["segment_frames"] = {str(k): int(v) for k, v in cfg.segment_frames.items()}
    try:
        demo = import_oculus(path, cfg.task, cfg.style, cut=cfg.cut, **overrides)
    except DemoFormatError as error:
        print(f"refused: {error}")
        return 1
    s = demo.source
    print(f"{path.name}: {s['n_frames_in_file']} frames, task {cfg.task}" + (f", style {s['style']}" if s["style"] else ""))
    print(f"cut ({s['cut']}): frames {s['trim_start']}-{s['trim_end']} ({demo.n_frames} kept), z offset {s['z_offset']:+.3f} m, "
          f"segments {s['segment_frames'] or 'none'}" + (f"; set by you: {', '.join(s['overridden'])}" if s["overridden"] else ""))
    if s["cut"] == "auto":
        for reason in auto_cut(path, read_vr_frames(path), cfg.task, cfg.style).reasons:
            print(f"  - {reason}")
    out_dir = Path(cfg.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figure = out_dir / f"{path.stem}_cut.png"
    plot_cut(path, demo, figure)
    saved = demo.save(out_dir / f"{path.stem}.jsonl")
    print(f"figure: {figure}\ndemonstration: {saved}")
    if cfg.attempts > 0:
        successes, attempts = success_share(demo, cfg.attempts, cfg.gripper_action_scale, cfg.noise_process, cfg.seed)
        print(f"augmentation (gripper scale {cfg.gripper_action_scale}, {cfg.noise_process} noise): "
              f"{successes} of {attempts} attempts succeeded, share {successes / attempts:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
