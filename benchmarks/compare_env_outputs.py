"""Do two checkouts step the envs the same? Record, then compare (for changes meant to be speed-only).

    PYTHONPATH=<checkout before> python benchmarks/compare_env_outputs.py record before.npz
    PYTHONPATH=. python benchmarks/compare_env_outputs.py record after.npz
    python benchmarks/compare_env_outputs.py compare before.npz after.npz

``record`` steps every task with the same random actions (120 steps, in [-1.2, 1.2] so that
clipping is exercised, episodes reset as they end) at N = 1 and 8 worlds, 4 worlds with the
``light`` randomisation and 1 with ``paper_hardware``, and saves the observations (with the
achieved and desired goals), rewards, truncation flags and the controls sent to MuJoCo.
``compare`` prints the largest absolute difference per array and overall.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

SETTINGS = ((1, "none"), (8, "none"), (4, "light"), (1, "paper_hardware"))
TASKS = ("reach", "push", "pick_and_place", "stack")
STEPS = 120


def record(out: Path) -> None:
    from torchrl_demoaug.envs.core import TaskSimulation
    from torchrl_demoaug.tasks import make_task

    arrays = {}
    for task in TASKS:
        for num_worlds, randomization in SETTINGS:
            sim = TaskSimulation(make_task(task), num_worlds, seed=3, randomization=randomization)
            rng = np.random.default_rng(1)
            rows = {"obs": [], "reward": [], "truncated": [], "ctrl": []}
            for _ in range(STEPS):
                result = sim.step(rng.uniform(-1.2, 1.2, (num_worlds, sim.action_dim)))
                o = result.obs
                rows["obs"].append(np.concatenate([o.observation, o.achieved_goal, o.desired_goal], axis=1))
                rows["reward"].append(result.reward)
                rows["truncated"].append(result.truncated)
                rows["ctrl"].append(sim._ctrl.copy())  # what the controller sent to MuJoCo
                if result.truncated.any():
                    sim.reset(result.truncated)
            sim.close()
            for name, values in rows.items():
                arrays[f"{task}/N{num_worlds}/{randomization}/{name}"] = np.array(values)
    np.savez(out, **arrays)
    print(f"{out}: {len(arrays)} arrays")


def compare(before: Path, after: Path) -> None:
    a, b = np.load(before), np.load(after)
    if set(a) != set(b):
        raise SystemExit(f"the recordings hold different arrays: {sorted(set(a) ^ set(b))}")
    worst = 0.0
    for key in sorted(a):
        if a[key].shape != b[key].shape:
            raise SystemExit(f"{key}: shape {a[key].shape} before, {b[key].shape} after")
        diff = float(np.abs(a[key].astype(np.float64) - b[key].astype(np.float64)).max(initial=0.0))
        worst = max(worst, diff)
        print(f"{key}: {diff:.3g}")
    print(f"largest difference over {len(a)} arrays: {worst:.3g}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("record").add_argument("out", type=Path)
    pair = commands.add_parser("compare")
    pair.add_argument("before", type=Path)
    pair.add_argument("after", type=Path)
    args = parser.parse_args()
    if args.command == "record":
        record(args.out)
    else:
        compare(args.before, args.after)


if __name__ == "__main__":
    main()
