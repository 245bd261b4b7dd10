"""The paper's metric: success rate of the deterministic policy at the last step."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type


@torch.no_grad()
def evaluate(env, policy) -> float:
    """One fixed-length episode in every world of ``env``; share that end in success."""
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(env.task.max_episode_steps, policy, break_when_any_done=False, auto_cast_to_device=True)
    solved = rollout["next", "is_success"][:, -1]
    # Counted, not averaged in float32: 36 of 40 must read 0.9, not 0.89999998 (which misses a 0.9 rule).
    return int(solved.sum()) / solved.numel()


@torch.no_grad()
def record_video(env, policy, path: Path, camera: str = "front", size=(512, 384), fps: int = 25,
                 device="cpu") -> Path:
    """An mp4 of one deterministic episode in world 0 of ``env`` (the policy's parameters on ``device``)."""
    import imageio

    frames = []
    td = env.reset()
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        for _ in range(env.task.max_episode_steps):
            frames.append(env.render(0, camera, *size))
            td = env.step(policy(td.to(device)).to("cpu"))["next"]
    frames.append(env.render(0, camera, *size))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimwrite(path, np.stack(frames), fps=fps)
    return path
