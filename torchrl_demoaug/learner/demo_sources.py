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

import json
import logging
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from tqdm import tqdm

from torchrl_demoaug.demos import format as demo_format
from torchrl_demoaug.demos.augment import DemoAugmenter, DemoFollower, load_demo_buffer, stack_episodes
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.nonhuman import Policy, oracle_demonstration, policy_demonstration
from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.demos.recordings import SHIPPED_DEMOS
from torchrl_demoaug.demos.tracking import Tracking
from torchrl_demoaug.envs.core import Observation, TaskSimulation
from torchrl_demoaug.learner import checkpoint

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


def _run_commit(run_dir: Path) -> str | None:
    """The git commit the run's last segment ran (its provenance.json), if it has one."""
    provenance = run_dir / "provenance.json"
    if not provenance.is_file():
        return None
    segments = json.loads(provenance.read_text()).get("segments") or [{}]
    return segments[-1].get("git_commit")


def agent_demonstration(task: str, run_dir: str | Path, gripper_action_scale: float) -> demo_format.Demonstration:
    """A trained agent's deterministic episode in the recording scene, as a Demonstration.

    ``run_dir``: a training run (its last checkpoint's actor is used). The run
    must be of ``task`` and have stepped its env at ``gripper_action_scale``
    (its actions mean that scale). The demonstration's source names the run,
    its epoch and its commit, so the buffer made from it can be traced back.
    """
    run_dir = Path(run_dir).expanduser()
    policy, config, epoch = checkpoint.load_run_policy(run_dir)
    run_task, run_scale = config["env"]["task"], config["env"].get("gripper_action_scale", 1.0)
    if run_task != task:
        raise ValueError(f"{run_dir} is a {run_task!r} run: its agent cannot demonstrate {task!r}")
    if run_scale != gripper_action_scale:
        raise ValueError(
            f"{run_dir} trained at gripper_action_scale {run_scale:g}, this demonstration is for "
            f"{gripper_action_scale:g}: the agent's gripper actions would mean something else"
        )

    def make_policy(sim: TaskSimulation) -> Policy:
        def act(obs: Observation) -> np.ndarray:
            td = TensorDict(
                observation=torch.from_numpy(obs.observation),
                desired_goal=torch.from_numpy(obs.desired_goal),
                batch_size=[1],
            )
            with torch.no_grad():
                return policy(td)["action"].numpy()

        return act

    source = {"kind": "trained_agent", "run": str(run_dir), "epoch": int(epoch), "git_commit": _run_commit(run_dir)}
    return policy_demonstration(task, make_policy, source, gripper_action_scale, config["env"].get("clock", False))


def tracking_of(cfg) -> Tracking:
    """The follower's settings of a ``demo`` or ``preplay`` config (options a saved config lacks: the defaults)."""
    return Tracking.from_config(cfg.get("tracking"))


def _augment(demo, make_sim: MakeSimulation, cfg, seed: int) -> TensorDict:
    sim = make_sim(cfg.num_worlds, seed)
    augmenter = DemoAugmenter(sim, demo, NoiseRanges.from_config(cfg.noise), seed=seed, tracking=tracking_of(cfg),
                              retries=cfg.get("retries", 0))
    # A bar: a paper-sized buffer is minutes of physics before the first training step.
    with tqdm(total=cfg.n_episodes, unit="episode", desc="augmenting the demo") as bar:
        episodes = augmenter.collect(cfg.n_episodes, progress=bar.update)
    log.info("augmented %d demo episodes: %d of %d attempts succeeded (%d of %d draws, %d retries each); failed: %s",
             len(episodes), augmenter.successes, augmenter.attempts, augmenter.draws_solved, augmenter.draws,
             augmenter.retries, augmenter.failures.summary() or "none")
    sim.close()
    return episodes


def _replay_recording(demo, make_sim: MakeSimulation, tracking: Tracking) -> TensorDict:
    """The recorded path tracked once, noise-free, at the recorded start and goal
    (where eq. 1-3 is the identity): the "no augmentation" buffer of one episode."""
    sim = make_sim(1, 0)
    follower = DemoFollower(
        demo, 1, sim.task.max_episode_steps, NoiseRanges(sigma=(0.0, 0.0)), np.random.default_rng(0), tracking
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
        if cfg.get("randomized", False):
            raise ValueError(f"demo.randomized=true augments under the run's randomisation; demo.buffer={cfg.buffer} "
                             f"was made by scripts/augment_demo.py without it: drop one of the two")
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
        buffer_clock, run_clock = meta.get("clock", False), env_cfg.get("clock", False)
        if buffer_clock != run_clock:
            raise ValueError(
                f"demo buffer {cfg.buffer} was made with clock={buffer_clock}, this run's env.clock is {run_clock}: "
                f"its observations have another width; make it again with scripts/augment_demo.py clock={run_clock}"
            )
        differs = tracking_differences(buffer_tracking(meta), tracking_of(cfg))
        if differs:
            raise ValueError(
                f"demo buffer {cfg.buffer} was tracked with other settings than this run's demo.tracking "
                f"({', '.join(differs)}): make it with scripts/augment_demo.py and these tracking.* settings, "
                f"or set demo.tracking to the buffer's"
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
    return _replay_recording(load_demonstration(cfg.name, task), make_sim, tracking_of(cfg))


def buffer_tracking(meta: dict) -> Tracking:
    """The follower settings a demo buffer was made with (buffers made before ``tracking`` was
    recorded give their gains, delay and clearance; the options added since were off)."""
    if "tracking" in meta:
        return Tracking.from_config(meta["tracking"])
    gains = meta.get("tracking_gains", Tracking().gains.tolist())
    return Tracking(position_gain=gains[0], gripper_gain=gains[3],
                    gripper_delay=meta.get("gripper_delay_steps", Tracking().gripper_delay),
                    clearance=meta.get("clearance", 0.0))


def tracking_differences(buffer: Tracking, run: Tracking) -> list[str]:
    """``["position_gain: buffer 10, run 20", ...]`` for every setting in which they differ."""
    mine, theirs = buffer.as_dict(), run.as_dict()
    return [f"{key}: buffer {mine[key]}, run {theirs[key]}" for key in mine if mine[key] != theirs[key]]
