"""Render the scripted oracle solving each task: one mp4 per task and a still of each.

    python scripts/render_tasks.py --out renders --figure docs/figures/tasks.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio
import numpy as np

from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.oracles import ScriptedPolicy
from torchrl_demoaug.tasks import TASKS, make_task


def render_episode(task: str, seed: int, size=(512, 384)) -> list[np.ndarray]:
    sim = TaskSimulation(make_task(task), num_worlds=1, seed=seed)
    policy = ScriptedPolicy(sim)
    obs = sim.reset()
    policy.reset()
    frames = [sim.render(0, "front", *size)]
    for _ in range(sim.task.max_episode_steps):
        obs = sim.step(policy.act(obs)).obs
        frames.append(sim.render(0, "front", *size))
    sim.close()
    return frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("renders"))
    parser.add_argument("--figure", type=Path, default=None, help="also write a 2 x 2 still (PNG) of the final frames")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    stills = []
    for task in TASKS:
        frames = render_episode(task, args.seed)
        path = args.out / f"{task}.mp4"
        imageio.mimwrite(path, np.stack(frames), fps=25)
        stills.append(frames[-1])
        print(f"{task}: {path} ({len(frames)} frames)")
    if args.figure:
        top, bottom = np.concatenate(stills[:2], axis=1), np.concatenate(stills[2:4], axis=1)
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        imageio.imwrite(args.figure, np.concatenate([top, bottom], axis=0))
        print("figure:", args.figure)


if __name__ == "__main__":
    main()
