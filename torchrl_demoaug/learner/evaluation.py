"""The paper's metric: success rate of the deterministic policy at the last step. Given an
``exploration`` module (learner/exploration.py), the same counts of the policy as it acts in
training: what its own episodes can hold of successes, not the paper's metric."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type

from torchrl_demoaug.demos.failures import FailureReport, failure_reasons, success_by_place, top_block_places
from torchrl_demoaug.envs.layout import block_tilt

EVALUATION_FILE = "evaluation.json"  # a run's final policy scored by scripts/evaluate.py --save, filed with its record
TRANSFER_FILE = "transfer.json"  # ... and zero-shot elsewhere (evaluate.py --sim panda-gym twin --save), likewise
TRANSFER_SCORES = ("own", "panda_gym", "panda_gym_open_start", "twin", "twin_stretched")  # one per sim scored
TRANSFER_KEYS = ("episodes", "seed", "epoch", *TRANSFER_SCORES)  # as transfer.json lists them
TRANSFER_MATCH = ("epoch", "seed", "episodes")  # one transfer.json: scores of one checkpoint, seed and episode count


def save_transfer(run_dir: Path, result: dict) -> tuple[Path, str | None]:
    """Write ``result`` (``{"episodes", "seed", "epoch", and any of TRANSFER_SCORES}``) to the run's
    ``transfer.json``, merged into the scores already there when they are of the same checkpoint, seed and
    episode count (another ``--sim``'s); a file of another checkpoint, seed or count is replaced, since one file
    describes one such triple. Returns the path and, when a file was replaced, what differed."""
    path = Path(run_dir) / TRANSFER_FILE
    replaced = None
    if path.is_file():
        existing = json.loads(path.read_text())
        differs = [f"{key} {existing.get(key)} (now {result[key]})"
                   for key in TRANSFER_MATCH if existing.get(key) != result[key]]
        if differs:
            replaced = f"replaced {path}: its scores were of {', '.join(differs)}"
        else:
            result = {**existing, **result}
    # The same key order whichever --sim came first: a record's diff shows what changed.
    ordered = {key: result[key] for key in TRANSFER_KEYS if key in result} | result
    path.write_text(json.dumps(ordered, indent=2) + "\n")
    return path, replaced


@torch.no_grad()
def _rollout(env, policy, exploration=None):
    if exploration is None:
        mode, act = ExplorationType.DETERMINISTIC, policy
    else:
        mode, act = ExplorationType.RANDOM, lambda td: exploration(policy(td))
    with set_exploration_type(mode):
        return env.rollout(env.task.max_episode_steps, act, break_when_any_done=False, auto_cast_to_device=True)


def _share(flags: torch.Tensor) -> float:
    # Counted, not averaged in float32: 36 of 40 must read 0.9, not 0.89999998 (which misses a 0.9 rule).
    return int(flags.sum()) / flags.numel()


def evaluate(env, policy, exploration=None) -> float:
    """One fixed-length episode in every world of ``env``; share that end in success."""
    return _share(_rollout(env, policy, exploration)["next", "is_success"][:, -1])


def evaluate_aside(env, policy) -> float:
    """As ``evaluate``, leaving ``env``'s random streams where they were: an extra evaluation (the
    cloned actor's, before the first episode) leaves the run's epochs to evaluate on the starts
    they would have without it (the deterministic policy draws nothing from the process's streams)."""
    stream = env.random_state()
    success = evaluate(env, policy)
    env.load_random_state(stream)
    return success


def evaluate_blocks(env, policy, exploration=None) -> tuple[float, list[float]]:
    """As ``evaluate``, and for each block (stack: bottom, top) the share of episodes
    that end with it within the task's distance of its own goal."""
    rollout = _rollout(env, policy, exploration)
    return _share(rollout["next", "is_success"][:, -1]), final_block_shares(env.task, rollout["next"][:, -1])


def success_by_handover(env, policy, width: int, exploration=None) -> list[tuple[int, int, int, float]]:
    """In an env whose every episode is pre-played (share 1), the policy's success (deterministic
    unless ``exploration`` is given) by where pre-play handed over: ``(first step, last step + 1,
    episodes, success share)`` per band of ``width`` steps. Where a reverse curriculum stands:
    the bands the policy finishes from."""
    rollout = _rollout(env, policy, exploration)
    handover = rollout["next", "preplay"].reshape(rollout.shape[0], -1).sum(-1)
    solved = rollout["next", "is_success"][:, -1].reshape(-1)
    bands = []
    for first in range(0, env.task.max_episode_steps, width):
        inside = (handover >= first) & (handover < first + width)
        share = _share(solved[inside]) if inside.any() else float("nan")
        bands.append((first, first + width, int(inside.sum()), share))
    return bands


def evaluate_with_reasons(env, policy, first_step_of_block=None) -> tuple[float, FailureReport, str]:
    """As ``evaluate``, and why each failed episode failed (``demos/failures.py``), told from its
    blocks' path; ``first_step_of_block``: per block, the step from which the run's demonstration
    turns to it (stack's top block: a hit before then is "other block hit"). Last, for stack, the
    success by where the top block started (``failures.success_by_place``; "" for other tasks)."""
    rollout = _rollout(env, policy)
    achieved = torch.cat([rollout["achieved_goal"][:, :1], rollout["next", "achieved_goal"]], 1).numpy()
    episodes, steps = achieved.shape[:2]
    positions = achieved.reshape(episodes, steps, -1, 3)
    goals = rollout["desired_goal"][:, 0].numpy().reshape(episodes, -1, 3)
    success = rollout["next", "is_success"][:, -1].reshape(-1).numpy()
    observations = torch.cat([rollout["observation"][:, :1], rollout["next", "observation"]], 1).numpy()
    tilts = np.stack([block_tilt(observations, k) for k in range(positions.shape[2])], -1)
    report = FailureReport()
    report.add(*failure_reasons(positions, goals, success, np.zeros(episodes, dtype=bool),
                                env.task.distance_threshold, first_step_of_block, tilts))
    by_place = success_by_place(top_block_places(positions[:, 0], goals), success) if env.task.name == "stack" else ""
    return float(success.mean()), report, by_place


def final_block_shares(task, last_step) -> list[float]:
    """Per block, the share of ``last_step``'s worlds where it is within ``task.distance_threshold`` of its goal."""
    close = task.object_distances(last_step["achieved_goal"], last_step["desired_goal"]) < task.distance_threshold
    return [_share(close[:, k]) for k in range(close.shape[-1])]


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
