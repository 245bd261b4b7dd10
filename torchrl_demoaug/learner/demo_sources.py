"""Where the demo storage's episodes come from: the paper's sources and ablations.

- ``human``: a shipped VR recording (or a demo file), augmented into
  ``n_episodes`` successful episodes;
- ``non_human``: the same, from one episode of a policy instead of a person: the
  scripted oracle, or the deterministic actor of a trained run (``policy_run``);
- ``no_augmentation``: the single recorded trajectory, replayed once at its
  recorded start and goal, without rescaling or noise;
- ``generated_successes``: empty at first; the agent's own successful
  episodes are converted and augmented into it during training
  (``torchrl_demoaug.demos.generated.GeneratedSuccesses``);
- ``none``: the baseline (no demo rows in any batch).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import numpy as np
from tensordict import TensorDict, TensorDictBase
from tqdm import tqdm

from torchrl_demoaug.demos import format as demo_format
from torchrl_demoaug.demos.augment import (
    DEFAULT_POSITION_GAIN,
    DemoAugmenter,
    DemoFollower,
    load_demo_buffer,
    stack_episodes,
    tracking_gains,
)
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.nonhuman import agent_demonstration, oracle_demonstration
from torchrl_demoaug.demos.oculus import SHIPPED_DEMOS, load_shipped
from torchrl_demoaug.envs.core import TaskSimulation

SOURCES = ("none", "human", "non_human", "no_augmentation", "generated_successes")
MakeSimulation = Callable[[int, int], TaskSimulation]  # (num_worlds, seed) -> the training task's simulation
log = logging.getLogger(__name__)


def load_demonstration(name_or_path: str, task: str) -> demo_format.Demonstration:
    """A shipped recording by name (``push_pickup``, ``push_drag``, ``pick_and_place``, ``stack``) or a demo file."""
    if name_or_path not in SHIPPED_DEMOS and not Path(name_or_path).expanduser().is_file():
        raise ValueError(f"demo {name_or_path!r} is neither a shipped recording ({', '.join(SHIPPED_DEMOS)}) "
                         f"nor a demo file")
    demo = load_shipped(name_or_path) if name_or_path in SHIPPED_DEMOS else demo_format.load(Path(name_or_path).expanduser())
    if demo.task != task:
        raise ValueError(
            f"demo {name_or_path!r} is a {demo.task!r} demonstration but the task is {task!r}: "
            f"pick a demo of this task (shipped: {', '.join(SHIPPED_DEMOS)}) or change env"
        )
    return demo


def position_gain_of(cfg) -> float:
    """The tracking gain of a ``demo`` or ``preplay`` config (configs saved before the option: the default)."""
    return float(cfg.get("tracking", {}).get("position_gain", DEFAULT_POSITION_GAIN))


def clearance_of(cfg) -> float:
    """How far a ``demo`` or ``preplay`` config bends stack's drag around the top block (configs saved before the option: 0)."""
    return float(cfg.get("tracking", {}).get("clearance", 0.0))


def tracking_gains_of(cfg):
    """The follower's gains of a ``demo`` or ``preplay`` config (``tracking.position_gain``)."""
    return tracking_gains(position_gain_of(cfg))


def _augment(demo, make_sim: MakeSimulation, cfg, seed: int) -> TensorDict:
    sim = make_sim(cfg.num_worlds, seed)
    augmenter = DemoAugmenter(sim, demo, NoiseRanges.from_config(cfg.noise), seed=seed, gains=tracking_gains_of(cfg),
                              clearance=clearance_of(cfg))
    # A bar: a paper-sized buffer is minutes of physics before the first training step.
    with tqdm(total=cfg.n_episodes, unit="episode", desc="augmenting the demo") as bar:
        episodes = augmenter.collect(cfg.n_episodes, progress=bar.update)
    log.info("augmented %d demo episodes: %d of %d attempts succeeded; failed: %s", len(episodes), augmenter.successes,
             augmenter.attempts, augmenter.failures.summary() or "none")
    sim.close()
    return episodes


def _replay_recording(demo, make_sim: MakeSimulation, gains) -> TensorDict:
    """The recorded path tracked once, noise-free, at the recorded start and goal
    (where eq. 1-3 is the identity): the "no augmentation" buffer of one episode."""
    sim = make_sim(1, 0)
    follower = DemoFollower(
        demo, 1, sim.task.max_episode_steps, NoiseRanges(sigma=(0.0, 0.0)), np.random.default_rng(0), gains
    )
    sim.reset_world(0, demo.object_starts, demo.goals)
    follower.reset(None, demo.object_starts[None], demo.goals[None])
    observations = [sim.observe()]
    actions, rewards = [], []
    for _ in range(sim.task.max_episode_steps):
        actions.append(follower.act(observations[-1].observation, sim.elapsed_steps).astype(np.float32))
        result = sim.step(actions[-1])
        observations.append(result.obs)
        rewards.append(result.reward)
    sim.close()
    return stack_episodes(observations, np.stack(actions), np.stack(rewards))


def initial_demo_episodes(cfg, env_cfg, make_sim: MakeSimulation, seed: int) -> TensorDictBase | None:
    """The demo storage's content at the start of training, per ``cfg`` (the ``demo`` config group).

    ``make_sim(num_worlds, seed)`` builds the training task's simulation (``env_cfg``,
    the ``env`` group), so demo episodes are made with the physics and action scale
    the agent trains with.
    """
    task = env_cfg.task
    if cfg.source not in SOURCES:
        raise ValueError(f"unknown demo source {cfg.source!r}; known: {', '.join(SOURCES)}")
    if cfg.source in ("none", "generated_successes"):
        return None
    if cfg.get("buffer"):
        episodes, meta = load_demo_buffer(cfg.buffer)
        if meta.get("task") != task:
            raise ValueError(f"demo buffer {cfg.buffer} holds {meta.get('task')!r} episodes, not {task!r}")
        buffer_scale, run_scale = meta.get("gripper_action_scale", 1.0), env_cfg.gripper_action_scale
        if buffer_scale != run_scale:
            raise ValueError(
                f"demo buffer {cfg.buffer} was made with gripper_action_scale {buffer_scale}, this run's env uses "
                f"{run_scale:g}: its actions would mean something else here; make it again with "
                f"scripts/augment_demo.py gripper_action_scale={run_scale:g}"
            )
        buffer_gain, run_gain = meta.get("tracking_gains", [DEFAULT_POSITION_GAIN])[0], position_gain_of(cfg)
        if buffer_gain != run_gain:
            raise ValueError(
                f"demo buffer {cfg.buffer} was tracked with position gain {buffer_gain:g}, this run's "
                f"demo.tracking.position_gain is {run_gain:g}: make it with scripts/augment_demo.py "
                f"tracking.position_gain={run_gain:g}, or set demo.tracking.position_gain={buffer_gain:g}"
            )
        return episodes
    if cfg.source == "human":
        return _augment(load_demonstration(cfg.name, task), make_sim, cfg, seed)
    if cfg.source == "non_human":
        if cfg.policy_run is None:
            demo = oracle_demonstration(task)
        else:
            demo = agent_demonstration(task, cfg.policy_run, env_cfg.gripper_action_scale)
        return _augment(demo, make_sim, cfg, seed)
    return _replay_recording(load_demonstration(cfg.name, task), make_sim, tracking_gains_of(cfg))
