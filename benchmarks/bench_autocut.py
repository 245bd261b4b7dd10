"""Success share of the augmentation with the authors' cut and the automatic cut (docs/BENCHMARKS.md).

    nice -n 10 python benchmarks/bench_autocut.py --attempts 256

For each shipped recording: the authors' cut and the automatic cut; for each
unseen recording (tests/data/oculus_unseen/, the authors' other
recordings): the automatic cut. Success shares are measured as
benchmarks/parity_checks.py's augmentation() does: 64 worlds, seed 0, at the
training settings (gripper scale 0.3, the authors' noise process) and at
the plain defaults (gripper scale 1, the Euler process). Prints a markdown table.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from torchrl_demoaug.demos.augment import augmenter_for
from torchrl_demoaug.demos.format import DemoFormatError, Demonstration
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.oculus import import_oculus
from torchrl_demoaug.demos.recordings import SHIPPED_DEMOS

UNSEEN_DIR = Path(__file__).resolve().parents[1] / "tests" / "data" / "oculus_unseen"
# file -> task the motion shows (tests/data/oculus_unseen/README.md); None: of no task (refused).
UNSEEN = {
    "test53.txt": "push",  # from behind: the closed hand pushes the block ahead of it, 5 cm short of the goal
    "test54.txt": "push",  # drag style, the hand rising 3 cm as it reaches the goal
    "test55.txt": "push",  # drag style: the closed fingers push the block along
    "test73.txt": "push",  # from behind, 4.5 cm short
    "test77.txt": "push",  # from behind, 4 cm short
    "test68.txt": "stack",
    "test76.txt": "push",  # of no task: the hand hovers, never closes, then tracking jumps 50 cm (refused)
}
SETTINGS = {"training": (0.3, "authors"), "defaults": (1.0, "euler")}


def success_share(demo: Demonstration, scale: float, process: str, attempts: int, seed: int = 0) -> float:
    """Successful attempts / attempts, as benchmarks/parity_checks.py's augmentation() measures it."""
    with augmenter_for(demo, num_worlds=64, seed=seed, gripper_action_scale=scale,
                       noise=NoiseRanges(process=process)) as augmenter:
        return augmenter.attempt(attempts)


def describe(demo: Demonstration) -> str:
    s = demo.source
    segments = ", ".join(f"{k} {v}" for k, v in s["segment_frames"].items())
    return f"{s['trim_start']}-{s['trim_end']}, z {s['z_offset']:+.3f}" + (f", {segments}" if segments else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--attempts", type=int, default=256)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    parser.add_argument("--only", nargs="*", default=None, help="file names to run (default: all)")
    args = parser.parse_args()

    rows = []
    for name, recording in SHIPPED_DEMOS.items():
        for cut in ("authors", "auto"):
            rows.append((f"{recording.file} ({name})", recording.path, recording.task, recording.style, cut))
    for file, task in UNSEEN.items():
        rows.append((f"{file} (unseen)", UNSEEN_DIR / file, task, None, "auto"))

    header = "| recording | task | cut | frames used | " + " | ".join(
        f"share, {s} (scale {SETTINGS[s][0]}, {SETTINGS[s][1]})" for s in args.settings
    ) + " |"
    print(header)
    print("|" + "---|" * (4 + len(args.settings)))
    for label, path, task, style, cut in rows:
        if args.only and path.name not in args.only:
            continue
        try:
            demo = import_oculus(path, task, style, cut=cut)
        except DemoFormatError as error:
            print(f"| {label} | {task} | {cut} | refused: {str(error).split(': ', 1)[1]} |" + " - |" * len(args.settings), flush=True)
            continue
        shares = [success_share(demo, *SETTINGS[s], args.attempts, args.seed) for s in args.settings]
        print(f"| {label} | {task} | {cut} | {describe(demo)} | " + " | ".join(f"{x:.3f}" for x in shares) + " |", flush=True)


if __name__ == "__main__":
    main()
