"""Train DDPG + HER with a demonstration buffer and pre-play (the paper's method).

    python scripts/train.py +exp=stack_preplay
    python scripts/train.py +exp=pick_and_place_human scale=small seed=1
    python scripts/train.py -m +exp=push_baseline,push_drag seed=0,1,2
    python scripts/train.py resume=runs/push/<run>        # continue a killed run

One epoch = ``cycles_per_epoch`` cycles; a cycle collects one episode in
every world, stores it, runs ``updates_per_cycle`` updates, then moves the
target networks once by tau (or every ``algo.target_update_every`` updates).
After each epoch: deterministic evaluation, logs, a checkpoint.
"""

from __future__ import annotations

import functools
import logging
import os
import time

import hydra
import torch
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.learner.agent import make_agent
from torchrl_demoaug.learner.checkpoint import TrainingState, claim_run_directory, save_checkpoint
from torchrl_demoaug.learner.demo_sources import initial_demo_episodes
from torchrl_demoaug.learner.evaluation import evaluate, evaluate_aside, record_video
from torchrl_demoaug.learner.factories import (
    make_buffer,
    make_collector,
    make_demo_simulation,
    make_eval_env,
    make_generated_successes,
    make_loss,
    make_normalizer_goals,
    make_preplay_curriculum,
    make_train_env,
    validate,
)
from torchrl_demoaug.learner.loss import cloning_weight, moves_targets, update, updates_actor
from torchrl_demoaug.learner.metrics import (
    MetricsCSV,
    log_epoch_to_wandb,
    loss_means,
    make_wandb_logger,
    run_summary,
    saved_metrics_rows,
    stop_rule_met,
)
from torchrl_demoaug.learner.pretraining import clone_demonstrations, cloning_updates
from torchrl_demoaug.learner.provenance import RunProvenance, refuse_resume_under_other_physics
from torchrl_demoaug.learner.replay import whole_episodes
from torchrl_demoaug.learner.resume import load_verified_checkpoint, resume_checkpoint, run_config

log = logging.getLogger("train")
OmegaConf.register_new_resolver("resume_or", lambda resume, default: resume if resume else default, replace=True)


@hydra.main(config_path="../conf", config_name="train", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> float:
    cfg, run_dir, resuming, resume_overrides = run_config(cfg)
    validate(cfg)
    if resuming:
        refuse_resume_under_other_physics(run_dir)
    run_lock = claim_run_directory(run_dir, new_run=not resuming)  # no second process trains into run_dir
    if not resuming:
        OmegaConf.save(cfg, run_dir / "train_config.yaml")
    torch.manual_seed(cfg.seed)
    update_threads = cfg.torch_threads or os.cpu_count() or 1
    device = torch.device(cfg.device)

    env, eval_env = make_train_env(cfg), make_eval_env(cfg)
    obs_dim = env.observation_spec["observation"].shape[-1]
    goal_dim = env.observation_spec["desired_goal"].shape[-1]
    agent = make_agent(obs_dim, goal_dim, env.action_spec.shape[-1], cfg.algo).to(device)
    loss, target_update, optimizer = make_loss(cfg, agent, env)
    buffer = make_buffer(cfg, env)
    generated = make_generated_successes(cfg)  # None unless demo=generated_successes
    normalizer_goals = make_normalizer_goals(cfg, buffer)
    curriculum = make_preplay_curriculum(cfg, env)  # None unless preplay.curriculum is set
    decaying_cloning = cfg.algo.get("bc_half_life_env_steps") is not None  # its weight halves every N env steps
    policy_delay = cfg.algo.get("policy_delay", 1)  # TD3's; DDPG and SAC move their actor every update
    # The targets move by tau once per cycle, after its last update (the paper code's), or every N updates.
    target_every = cfg.algo.target_update_every or cfg.scale.updates_per_cycle

    training_state = TrainingState(
        {"loss": loss, "normalizer": agent.normalizer, "optimizer": optimizer, "generated_successes": generated,
         "preplay_curriculum": curriculum},
        actor=agent.actor,
        dims={"obs": obs_dim, "goal": goal_dim, "action": env.action_spec.shape[-1]},
        config=OmegaConf.to_container(cfg),
        random_envs={"eval": eval_env},  # its episodes' starts run on from epoch to epoch
    )
    start_epoch, env_steps, wall_clock, run_id, setup_s = 0, 0, 0.0, None, None
    cloned_success = None  # the cloned actor's evaluation (stop.count_cloned counts it), if the run clones one
    checkpoint = resume_checkpoint(run_dir, cfg.resume_fallback) if resuming else None
    if checkpoint is not None:
        saved_state = load_verified_checkpoint(checkpoint, buffer, run_dir)
        counters = training_state.restore(saved_state)
        start_epoch, env_steps, wall_clock = counters["epoch"] + 1, counters["env_steps"], counters["wall_clock"]
        run_id, cloned_success = counters["run_id"], counters.get("cloned_success")
        log.info("resuming %s at epoch %d", run_dir, start_epoch)
    else:
        setup_start = time.perf_counter()
        demos = initial_demo_episodes(cfg.demo, cfg.env, functools.partial(make_demo_simulation, cfg), cfg.seed)
        if demos is not None:
            buffer.storage.add_demos(demos)
        cloning_steps = cloning_updates(cfg.algo.get("bc_pretrain_updates", 0), cfg.algo.get("bc_pretrain_passes"),
                                        demos.numel() if demos is not None else 0, cfg.scale.batch_size)
        if cloning_steps:
            torch.set_num_threads(update_threads)
            cloning = clone_demonstrations(agent, demos, cloning_steps, cfg.scale.batch_size,
                                           cfg.algo.bc_pretrain_lr, cfg.seed)
            log.info("cloned the demo buffer into the actor: %d updates of %d (%.1f passes over its %d rows), loss %.4f",
                     cloning_steps, cfg.scale.batch_size, cloning_steps * cfg.scale.batch_size / demos.numel(),
                     demos.numel(), cloning)
            torch.set_num_threads(1)
            cloned_success = evaluate_aside(eval_env, agent.policy)
            log.info("the cloned actor succeeds in %.2f of %d evaluation episodes", cloned_success, cfg.scale.eval_episodes)
        setup_s = time.perf_counter() - setup_start

    provenance = RunProvenance(run_dir, cfg.device, resuming, torch_threads=update_threads, setup_s=setup_s,
                               overrides=resume_overrides, cloned_success=None if resuming else cloned_success)
    wandb_logger = make_wandb_logger(cfg.logger, run_dir, run_id)
    metrics = MetricsCSV(run_dir / "metrics.csv", saved_metrics_rows(run_dir, saved_state) if checkpoint else None)
    collector = make_collector(cfg, env, agent.exploration_policy)
    if checkpoint is not None:
        collector.set_seed(counters["env_seed"])  # every worker's env and pre-play continue on fresh streams
        training_state.restore_random_streams(saved_state)  # last: a resume then draws what the run would have
    batches = iter(collector)
    cycles = cfg.scale.cycles_per_epoch
    progress = tqdm(total=cfg.epochs * cycles, initial=start_epoch * cycles, desc="train", unit="cycle")

    stop_reason = stop_rule_met(cfg.stop, metrics.rows, cloned_success)
    for epoch in range(start_epoch, cfg.epochs if stop_reason is None else start_epoch):
        epoch_start, collect_time, update_time = time.perf_counter(), 0.0, 0.0
        losses, train_success, preplay_outcomes = [], [], []
        for cycle in range(cycles):
            # collect: one episode in every world (torch on one thread: more would spin against the physics threads)
            torch.set_num_threads(1)
            t0 = time.perf_counter()
            collected = next(batches).reshape(-1, env.task.max_episode_steps)  # [episodes, T]
            episodes = whole_episodes(collected)
            buffer.extend(episodes)
            agent.normalizer.update(episodes["observation"], normalizer_goals(episodes))
            if generated is not None and generated.add_episodes(episodes):
                made = generated.generate(cfg.demo.per_success, max_attempts=4 * cfg.demo.per_success)
                if made is not None and made.shape[0]:
                    buffer.storage.add_demos(made)
            solved = episodes["next", "is_success"][:, -1].reshape(-1)
            train_success.append(solved.float().mean().item())
            if cfg.preplay.enabled:
                preplayed_steps = episodes["next", "preplay"].reshape(solved.numel(), -1).sum(-1)
                preplay_outcomes.append(solved[preplayed_steps > 0])
            env_steps += collected.numel()
            t1 = time.perf_counter()
            # learn: a share of every batch from the demo storage, hindsight goals on agent rows
            torch.set_num_threads(update_threads)
            if decaying_cloning:
                loss.bc_weight = cloning_weight(cfg.algo.bc_weight, cfg.algo.bc_half_life_env_steps, env_steps)
            first_update = (epoch * cycles + cycle) * cfg.scale.updates_per_cycle
            for index in range(first_update, first_update + cfg.scale.updates_per_cycle):
                batch = agent.normalizer(buffer.sample().to(device))
                losses.append(update(loss, optimizer, batch, updates_actor(index, policy_delay)))
                if moves_targets(index, target_every):
                    target_update.step()
            collector.update_policy_weights_()
            collect_time += t1 - t0
            update_time += time.perf_counter() - t1
            progress.update(1)

        torch.set_num_threads(1)
        eval_success = evaluate(eval_env, agent.policy)
        wall_clock += time.perf_counter() - epoch_start
        row = {
            "epoch": epoch,
            "eval_success": eval_success,
            "train_success": sum(train_success) / len(train_success),
            "env_steps": env_steps,
            "episodes": env_steps // env.task.max_episode_steps,
            "wall_clock_s": round(wall_clock, 2),
            **loss_means(losses),
            "agent_episodes": len(buffer.storage.agent),
            "demo_episodes": buffer.storage.num_demo_episodes(),
            "env_steps_per_s": round(cycles * cfg.scale.num_worlds * env.task.max_episode_steps / collect_time, 1),
            "updates_per_s": round(cycles * cfg.scale.updates_per_cycle / update_time, 2),
        }
        if decaying_cloning:
            row["bc_weight"] = loss.bc_weight
        if cfg.preplay.enabled:  # how the pre-played training episodes end (exploration included)
            row["preplay_success"] = torch.cat(preplay_outcomes).float().mean().item()
        if curriculum is not None:  # the next epoch's shortest pre-play, and the policy's success from there
            row["preplay_floor_success"] = curriculum.advance(agent.policy)
            row["preplay_floor"] = curriculum.floor
        metrics.log(row)
        progress.set_postfix(epoch=epoch, eval=f"{eval_success:.2f}")
        video = None
        if cfg.video_every and (epoch + 1) % cfg.video_every == 0:
            video = record_video(eval_env, agent.policy, run_dir / "videos" / f"epoch_{epoch:04d}.mp4", device=device)
        if wandb_logger is not None:
            log_epoch_to_wandb(wandb_logger, row, epoch, video)
        # The next epoch's episodes come from this seed: a resumed run collects fresh ones.
        env_seed = cfg.seed + 1000 * (epoch + 1)
        collector.set_seed(env_seed)
        state = training_state.capture(
            epoch=epoch, env_steps=env_steps, wall_clock=wall_clock, env_seed=env_seed, metrics_rows=metrics.rows,
            run_id=wandb_logger.experiment.id if wandb_logger is not None else None, cloned_success=cloned_success,
        )
        save_checkpoint(run_dir, state, buffer)
        provenance.epoch_done(epoch)
        stop_reason = stop_rule_met(cfg.stop, metrics.rows, cloned_success)
        if stop_reason is not None:
            log.info("stopping after epoch %d: %s", epoch, stop_reason)
            break

    provenance.finish(stop_reason or f"trained all {cfg.epochs} epochs")
    progress.close()
    collector.shutdown()
    eval_env.close()
    if curriculum is not None:
        curriculum.close()
    run_lock.close()
    if wandb_logger is not None:
        wandb_logger.experiment.finish()  # its sync hints now, so that the run's last line is the summary
    final = metrics.rows[-1]["eval_success"] if metrics.rows else float("nan")
    log.info("done: %s", run_dir)
    log.info(run_summary(cfg.env.task, cfg.stop, metrics.rows, setup_s, cloned_success))
    return float(final)


if __name__ == "__main__":
    os.environ.setdefault("WANDB_MODE", "offline")
    main()
