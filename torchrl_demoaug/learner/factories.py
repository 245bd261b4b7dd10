"""Small named factories that build each part of a training run from its config."""

from __future__ import annotations

import functools

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from torchrl.collectors import Collector
from torchrl.envs import EnvBase
from torchrl.objectives import SACLoss, SoftUpdate, TD3Loss, ValueEstimators

from torchrl_demoaug.demos.generated import GeneratedSuccesses
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.envs import PandaEnv, TaskSimulation
from torchrl_demoaug.learner.agent import Agent
from torchrl_demoaug.learner.demo_sources import SOURCES, load_demonstration, tracking_of
from torchrl_demoaug.learner.loss import DDPGHERLoss, cloning_weight
from torchrl_demoaug.learner.preplay import PrePlay, PrePlayEnv, ReverseCurriculum
from torchrl_demoaug.learner.pretraining import cloning_updates
from torchrl_demoaug.learner.replay import make_replay_buffer
from torchrl_demoaug.sim import check_backend
from torchrl_demoaug.sim.randomization import Randomization
from torchrl_demoaug.tasks import TASKS, Task, make_task

# The keys of each conf/algo/<name>.yaml beside those of conf/algo/_shared.yaml: an override
# of a key an algorithm does not read is refused instead of silently ignored.
SHARED_ALGO_KEYS = {"name", "gamma", "lr_actor", "lr_critic", "tau", "target_update_every", "hidden", "critic_layer_norm", "norm_eps", "norm_clip"}
ALGO_KEYS = {
    "ddpg": {"action_l2", "clip_target", "noise_sigma", "random_action_share", "bc_weight", "bc_q_filter",
             "bc_half_life_env_steps", "bc_pretrain_updates", "bc_pretrain_passes", "bc_pretrain_lr"},
    "td3": {"policy_noise", "noise_clip", "policy_delay", "noise_sigma", "random_action_share"},
    "sac": {"alpha_init", "lr_alpha"},
}
NORMALIZER_GOALS = ("relabelled", "collected")  # buffer.normalizer_goals: as sampled, or as collected


def validate(cfg: DictConfig) -> None:
    """Fail before any work starts, with a message that names the fix."""
    for key in ("seed", "epochs", "video_every"):
        value = cfg.get(key)
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            raise ValueError(f"{key}={value!r} must be an integer >= 0")
    threads = cfg.get("torch_threads")
    if threads is not None and (not isinstance(threads, int) or isinstance(threads, bool) or threads < 1):
        raise ValueError(f"torch_threads={threads!r} must be null (one per core) or an integer >= 1")
    try:
        device = torch.device(cfg.device)
    except RuntimeError as error:
        raise ValueError(f"device={cfg.device!r} is not a torch device; use cpu or cuda[:N]") from error
    if device.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device={cfg.device}: torch sees no CUDA GPU on this machine; use device=cpu")
    if cfg.env.task not in TASKS:
        raise ValueError(f"env.task={cfg.env.task!r} is not a task; use one of {', '.join(TASKS)}")
    if cfg.algo.name not in ALGO_KEYS:
        raise ValueError(f"algo={cfg.algo.name!r} is not supported; use one of {', '.join(ALGO_KEYS)}")
    ignored = sorted(set(cfg.algo) - SHARED_ALGO_KEYS - ALGO_KEYS[cfg.algo.name])
    if ignored:
        raise ValueError(
            f"algo={cfg.algo.name} does not use {', '.join(f'algo.{k}' for k in ignored)}; its own keys are "
            f"{', '.join(sorted(ALGO_KEYS[cfg.algo.name]))} (conf/algo/{cfg.algo.name}.yaml)"
        )
    every = cfg.algo.target_update_every
    if every is not None and not (isinstance(every, int) and every >= 1):
        raise ValueError(f"algo.target_update_every={every} must be null (once per cycle, the paper's) or an integer >= 1")
    cloning_weight(cfg.algo.get("bc_weight", 0.0), cfg.algo.get("bc_half_life_env_steps"), 0)  # a half-life <= 0 fails here
    pretrain = cfg.algo.get("bc_pretrain_updates", 0)
    if not (isinstance(pretrain, int) and pretrain >= 0) or cfg.algo.get("bc_pretrain_lr", 1.0) <= 0:
        raise ValueError(f"algo.bc_pretrain_updates={pretrain} must be an integer >= 0 and "
                         f"algo.bc_pretrain_lr={cfg.algo.get('bc_pretrain_lr')} > 0")
    passes = cfg.algo.get("bc_pretrain_passes")
    cloning_updates(pretrain, passes, 1, 1)  # both set, or passes <= 0, fails here
    if (pretrain or passes) and cfg.demo.source in ("none", "generated_successes"):
        key = f"algo.bc_pretrain_updates={pretrain}" if pretrain else f"algo.bc_pretrain_passes={passes}"
        raise ValueError(f"{key} clones the demo buffer, but demo.source="
                         f"{cfg.demo.source} has none at the start: set it to 0 / null or choose demo=human")
    if cfg.stop.get("count_cloned"):
        if not (pretrain or passes):
            raise ValueError("stop.count_cloned=true counts the cloned actor's evaluation, but the run clones none: "
                             "set algo.bc_pretrain_updates or algo.bc_pretrain_passes, or stop.count_cloned=false")
        if cfg.stop.consecutive < 2:
            raise ValueError(f"stop.count_cloned=true needs stop.consecutive >= 2 (it is {cfg.stop.consecutive}): "
                             "a run stopped by the cloned actor's evaluation alone would train no epoch")
    delay = cfg.algo.get("policy_delay", 1)
    if not (isinstance(delay, int) and delay >= 1):
        raise ValueError(f"algo.policy_delay={delay} must be an integer >= 1 (1: every update, 2: TD3's delay)")
    if cfg.demo.source not in SOURCES:
        raise ValueError(f"demo.source={cfg.demo.source!r} is unknown; use one of {', '.join(SOURCES)}")
    if not 0.0 <= cfg.demo.share <= 1.0:
        raise ValueError(f"demo.share={cfg.demo.share} must be in [0, 1] (0.25 in the paper, 0 for the baseline)")
    if cfg.demo.source == "none" and cfg.demo.share > 0:
        raise ValueError("demo.source=none draws no demo rows: set demo.share=0 or choose a demo source (demo=human)")
    if cfg.demo.source in ("human", "no_augmentation") and not cfg.demo.get("buffer"):
        load_demonstration(cfg.demo.name, cfg.env.task)  # raises if the demo is of another task
    if cfg.preplay.enabled:
        load_demonstration(cfg.preplay.demo, cfg.env.task)
    for group in ("demo", "preplay"):
        try:
            tracking_of(cfg[group])
        except ValueError as error:
            raise ValueError(f"{group}.{error}") from None
    curriculum = cfg.preplay.get("curriculum")
    if curriculum is not None:
        if not cfg.preplay.enabled:
            raise ValueError("preplay.curriculum is set but pre-play is off: add preplay=demo or drop the curriculum")
        if cfg.collector.backend != "direct":
            # The curriculum moves the pre-play of the env in this process; workers' envs are out of its reach.
            raise ValueError(f"preplay.curriculum needs collector=direct, not collector.backend={cfg.collector.backend}")
        missing = {"start", "step", "success"} - set(curriculum)
        if missing:
            raise ValueError(f"preplay.curriculum lacks {', '.join(sorted(missing))} (conf/preplay/demo.yaml)")
    if cfg.buffer.normalizer_goals not in NORMALIZER_GOALS:
        raise ValueError(f"buffer.normalizer_goals={cfg.buffer.normalizer_goals!r}: use {' or '.join(NORMALIZER_GOALS)}")
    if cfg.collector.backend not in ("direct", "process", "ray"):
        raise ValueError(f"collector.backend={cfg.collector.backend!r}: use direct, process or ray")
    if type(cfg.env.get("clock", False)) is not bool:  # 1 or "yes" would pass a truth test
        raise ValueError(f"env.clock={cfg.env.clock!r} must be true or false")
    randomization_of(cfg)  # an unknown preset or a bad range fails here, naming it
    check_backend(backend_of(cfg))
    if cfg.scale.num_worlds < 1 or cfg.scale.cycles_per_epoch < 1:
        raise ValueError("scale.num_worlds and scale.cycles_per_epoch must be >= 1")


def make_task_of(cfg: DictConfig) -> Task:
    return make_task(cfg.env.task, redraw_solved_starts=cfg.env.redraw_solved_starts)


def randomization_of(cfg: DictConfig) -> Randomization:
    """``cfg.env.randomization``: a preset's name (none, light, paper_hardware) or a mapping of ranges
    (optionally with a ``preset`` key); configs from before the option count as none."""
    value = cfg.env.get("randomization", "none")
    if isinstance(value, DictConfig):
        value = OmegaConf.to_container(value, resolve=True)
    return Randomization.from_config(value)


def backend_of(cfg: DictConfig) -> str:
    """``cfg.env.backend``: the physics engine, mujoco (C MuJoCo) or warp (MuJoCo Warp); configs from
    before the option count as mujoco. MuJoCo Warp steps on the run's ``device``; C MuJoCo on the CPU."""
    return cfg.env.get("backend", "mujoco")


def clock_of(cfg: DictConfig) -> bool:
    """``cfg.env.clock``: whether the observation ends with the episode clock; configs from before the
    option had none."""
    return bool(cfg.env.get("clock", False))


def make_simulation(cfg: DictConfig, num_worlds: int, seed: int, randomization=None) -> TaskSimulation:
    """The task's simulation as conf/env sets it up: demo generation uses the training env's own
    actions, and its nominal physics unless ``randomization`` is given."""
    return TaskSimulation(
        make_task_of(cfg),
        num_worlds,
        seed,
        gripper_action_scale=cfg.env.gripper_action_scale,
        randomization=randomization if randomization is not None else "none",
        backend=backend_of(cfg),
        physics_device=str(cfg.device),
        clock=clock_of(cfg),
    )


def make_demo_simulation(cfg: DictConfig, num_worlds: int, seed: int) -> TaskSimulation:
    """The simulation the demo episodes are made in: nominal, or with ``demo.randomized`` under the
    training env's randomisation (each augmented episode then shows its own world's reach, lag and
    finger start, e.g. opening closed fingers before the grasp)."""
    randomized = cfg.demo.get("randomized", False)
    return make_simulation(cfg, num_worlds, seed, randomization_of(cfg) if randomized else None)


def make_panda_env(cfg: DictConfig, num_worlds: int, seed: int, randomization=None) -> PandaEnv:
    """The env as conf/env sets it up, randomised as ``cfg.env.randomization`` says (or ``randomization``)."""
    return PandaEnv(
        make_task_of(cfg),
        num_worlds=num_worlds,
        seed=seed,
        gripper_action_scale=cfg.env.gripper_action_scale,
        randomization=randomization if randomization is not None else randomization_of(cfg),
        backend=backend_of(cfg),
        physics_device=str(cfg.device),
        clock=clock_of(cfg),
    )


def make_train_env(cfg: DictConfig, num_worlds: int | None = None, worker: int = 0) -> EnvBase:
    """The training env of collection worker ``worker``: its worlds' and pre-play's random
    streams are its own, spawned from the run seed (``set_seed`` re-seeds both)."""
    num_worlds = num_worlds or cfg.scale.num_worlds
    seed = worker_seed(cfg.seed, worker)
    env = make_panda_env(cfg, num_worlds, seed)
    if not cfg.preplay.enabled:
        return env
    preplay = PrePlay(
        load_demonstration(cfg.preplay.demo, cfg.env.task),
        num_worlds=num_worlds,
        episode_steps=env.task.max_episode_steps,
        share=cfg.preplay.share,
        noise=NoiseRanges.from_config(cfg.preplay.noise),
        seed=seed,
        tracking=tracking_of(cfg.preplay),
    )
    return PrePlayEnv(env, preplay)


CURRICULUM_STREAM = 2**16  # the curriculum's evaluation draws as a collection worker of this index would


def make_preplay_curriculum(cfg: DictConfig, env: EnvBase) -> ReverseCurriculum | None:
    """The reverse curriculum over the training env's pre-play (``preplay.curriculum``), judged in
    ``scale.eval_episodes`` pre-played evaluation episodes of its own stream; None when not set."""
    curriculum = cfg.preplay.get("curriculum")
    if not cfg.preplay.enabled or curriculum is None:
        return None
    judge = make_train_env(cfg, cfg.scale.eval_episodes, worker=CURRICULUM_STREAM)
    return ReverseCurriculum(env.transform, judge, curriculum.start, curriculum.step, curriculum.success,
                             curriculum.get("band"))


def worker_seed(run_seed: int, worker: int) -> int:
    """Worker 0 keeps the run seed; each other worker gets a seed of its own, derived from it."""
    return run_seed if worker == 0 else int(np.random.SeedSequence([run_seed, worker]).generate_state(1)[0])


def make_eval_env(cfg: DictConfig) -> PandaEnv:
    # A seed stream apart from training's, so evaluation episodes are not training episodes.
    return make_panda_env(cfg, cfg.scale.eval_episodes, cfg.seed + 10_000)


def make_loss(cfg: DictConfig, agent: Agent, env: EnvBase):
    """Loss module, target updater and one optimiser over actor and critic."""
    algo = cfg.algo
    if algo.name == "ddpg":
        loss = DDPGHERLoss(agent.actor, agent.critic, gamma=algo.gamma, action_l2=algo.action_l2,
                           clip_target=algo.clip_target, bc_weight=algo.bc_weight,
                           bc_q_filter=algo.get("bc_q_filter", True))
        actor_params, critic_params = loss.actor_network_params, loss.value_network_params
    elif algo.name == "td3":
        loss = TD3Loss(agent.actor, agent.critic, action_spec=env.full_action_spec_unbatched["action"],
                       num_qvalue_nets=2, policy_noise=algo.policy_noise, noise_clip=algo.noise_clip)
        loss.make_value_estimator(ValueEstimators.TD0, gamma=algo.gamma)
        actor_params, critic_params = loss.actor_network_params, loss.qvalue_network_params
    else:
        loss = SACLoss(agent.actor, agent.critic, num_qvalue_nets=2, alpha_init=algo.alpha_init,
                       action_spec=env.full_action_spec_unbatched["action"])
        loss.make_value_estimator(ValueEstimators.TD0, gamma=algo.gamma)
        actor_params, critic_params = loss.actor_network_params, loss.qvalue_network_params
    groups = [
        {"params": list(actor_params.values(True, True)), "lr": algo.lr_actor},
        {"params": list(critic_params.values(True, True)), "lr": algo.lr_critic},
    ]
    if algo.name == "sac":
        groups.append({"params": [loss.log_alpha], "lr": algo.lr_alpha})
    return loss, SoftUpdate(loss, tau=algo.tau), make_optimizer(groups)


def make_optimizer(param_groups) -> torch.optim.Optimizer:
    # fused: one kernel for all parameters, instead of the default per-tensor
    # loop, which is slow on CPU where torch does not pick the foreach path.
    return torch.optim.Adam(param_groups, fused=True)


def make_buffer(cfg: DictConfig, env: EnvBase):
    return make_replay_buffer(
        env.task.compute_reward,
        max_agent_episodes=cfg.buffer.max_agent_episodes,
        max_demo_episodes=cfg.buffer.max_demo_episodes,
        batch_size=cfg.scale.batch_size,
        demo_share=cfg.demo.share,
        her=cfg.buffer.her,
        her_k=cfg.buffer.her_k,
        seed=cfg.seed,
    )


def make_normalizer_goals(cfg: DictConfig, buffer):
    """What the goal normaliser learns its statistics from (``validate`` checked the choice):
    ``episodes -> goals [E, T, goal_dim]``."""
    if cfg.buffer.normalizer_goals == "relabelled":
        return buffer.sampler.goals_as_sampled
    return lambda episodes: episodes["desired_goal"]


def make_generated_successes(cfg: DictConfig) -> GeneratedSuccesses | None:
    """The "generated successes" ablation's augmenter, with a sim of its own; None for other demo sources."""
    if cfg.demo.source != "generated_successes":
        return None
    sim = make_simulation(cfg, cfg.demo.num_worlds, cfg.seed)
    return GeneratedSuccesses(sim, NoiseRanges.from_config(cfg.demo.noise), seed=cfg.seed, tracking=tracking_of(cfg.demo))


def make_collector(cfg: DictConfig, env: EnvBase, policy) -> Collector:
    """One batch = one fixed-length episode in every world.

    ``collector.backend=direct`` steps ``env`` in this process; ``process`` or
    ``ray`` split the worlds over ``collector.workers`` torchrl workers, each
    building its own env (batches then come as ``[workers, worlds, T]``).
    """
    frames = cfg.scale.num_worlds * env.task.max_episode_steps
    # A finite budget (the whole run's), as the Ray collector stops at once on an endless one.
    total = cfg.epochs * cfg.scale.cycles_per_epoch * frames
    # Every batch starts from a reset of every world: a world whose physics had to be
    # reset mid-episode would otherwise stay out of step with the batch's rows.
    devices = {"policy_device": cfg.device, "env_device": "cpu", "storing_device": "cpu", "reset_at_each_iter": True}
    # No transforms added for the policy: it reads no "is_init" (torchrl 0.15 would warn, 0.16 add an
    # InitTracker). Ray's collector takes no such flag and does not warn.
    no_policy_transforms = {"auto_register_policy_transforms": False}
    backend, workers = cfg.collector.backend, cfg.collector.workers
    if backend == "direct":
        return Collector(env, policy, frames_per_batch=frames, total_frames=total, **devices, **no_policy_transforms)
    if backend not in ("process", "ray") or workers < 1 or cfg.scale.num_worlds % workers:
        raise ValueError(
            f"collector.backend={backend!r} with {workers} workers: use direct, process or ray, "
            f"with scale.num_worlds ({cfg.scale.num_worlds}) a multiple of collector.workers"
        )
    make_envs = [functools.partial(make_train_env, cfg, cfg.scale.num_worlds // workers, k) for k in range(workers)]
    collector = Collector(make_envs, policy, frames_per_batch=frames, total_frames=total, backend=backend,
                          num_collectors=workers, sync=True, **devices,
                          **(no_policy_transforms if backend == "process" else {}))
    collector.set_seed(cfg.seed)
    return collector
