"""Seconds per training epoch, split into collection, updates, evaluation and checkpoint
(results: docs/BENCHMARKS.md).

    python benchmarks/bench_train.py --repeats 5 --tasks pick_and_place stack

Builds a run exactly as scripts/train.py does (the same factories, the same
``update``) for ``+exp=<task>_baseline scale=<scale>``, and times, in
interleaved repeats, at each torch thread count in ``--threads`` and in
train.py's phased schedule (one thread while collecting, the most while
updating): one cycle of collection (one episode in every world, stored,
normaliser updated) and one cycle of updates; then one deterministic evaluation, and one checkpoint of a FULL
agent buffer (``buffer.max_agent_episodes`` episodes, filled with copies of
collected ones). An epoch is ``cycles_per_epoch`` cycles plus one evaluation
and one checkpoint; medians of the repeats.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir

from torchrl_demoaug.learner.agent import make_agent
from torchrl_demoaug.learner.checkpoint import TrainingState, save_checkpoint
from torchrl_demoaug.learner.evaluation import evaluate
from torchrl_demoaug.learner.factories import (
    make_buffer,
    make_collector,
    make_eval_env,
    make_loss,
    make_normalizer_goals,
    make_train_env,
)
from torchrl_demoaug.learner.loss import update
from torchrl_demoaug.learner.replay import whole_episodes

CONF = str(Path(__file__).resolve().parents[1] / "conf")


class Run:
    """The parts of one training run, built as train.py builds them."""

    def __init__(self, task: str, scale: str):
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
            self.cfg = compose("train", overrides=[f"+exp={task}_baseline", f"scale={scale}"])
        cfg = self.cfg
        self.env, self.eval_env = make_train_env(cfg), make_eval_env(cfg)
        obs_dim = self.env.observation_spec["observation"].shape[-1]
        goal_dim = self.env.observation_spec["desired_goal"].shape[-1]
        self.agent = make_agent(obs_dim, goal_dim, 4, cfg.algo)
        self.loss, self.target_update, self.optimizer = make_loss(cfg, self.agent, self.env)
        self.buffer = make_buffer(cfg, self.env)
        self.normalizer_goals = make_normalizer_goals(cfg, self.buffer)
        self.collector = make_collector(cfg, self.env, self.agent.exploration_policy)
        self.batches = iter(self.collector)
        self.steps = self.env.task.max_episode_steps

    def collect(self) -> None:
        episodes = whole_episodes(next(self.batches).reshape(-1, self.steps))
        self.buffer.extend(episodes)
        self.agent.normalizer.update(episodes["observation"], self.normalizer_goals(episodes))

    def updates(self) -> None:
        for _ in range(self.cfg.scale.updates_per_cycle):
            update(self.loss, self.optimizer, self.agent.normalizer(self.buffer.sample()))
        self.target_update.step()

    def evaluate(self) -> None:
        evaluate(self.eval_env, self.agent.policy)

    def fill_buffer(self) -> None:
        """Every agent slot taken, with copies of the episodes collected so far."""
        storage, capacity = self.buffer.storage.agent, self.cfg.buffer.max_agent_episodes
        held = storage.get(torch.arange(len(storage)))
        while len(storage) < capacity:
            self.buffer.extend(held[: capacity - len(storage)])

    def checkpoint(self, directory: Path) -> None:
        state = TrainingState(
            {"loss": self.loss, "normalizer": self.agent.normalizer, "optimizer": self.optimizer},
            actor=self.agent.actor, dims={}, config={},
        ).capture(epoch=0)
        save_checkpoint(directory, state, self.buffer)


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def bench(task: str, scale: str, repeats: int, threads: list[int]) -> dict[str, float]:
    run = Run(task, scale)
    run.collect()  # a first batch so that updates can sample
    times: dict[str, list[float]] = {"evaluate": [], "checkpoint": []}
    times.update({f"{part}_{t}": [] for t in [*threads, "phased"] for part in ("collect", "update")})
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(repeats):
            # A cycle as train.py runs it at each thread count: the policy's forward passes
            # during collection use the same torch threads as the updates.
            for t in threads:
                torch.set_num_threads(t)
                times[f"collect_{t}"].append(timed(run.collect))
                times[f"update_{t}"].append(timed(run.updates))
            # train.py's schedule: one thread while collecting, the most while updating.
            torch.set_num_threads(1)
            times["collect_phased"].append(timed(run.collect))
            torch.set_num_threads(max(threads))
            times["update_phased"].append(timed(run.updates))
            torch.set_num_threads(1)
            times["evaluate"].append(timed(run.evaluate))
            if r == 0:
                run.fill_buffer()
            times["checkpoint"].append(timed(lambda: run.checkpoint(Path(tmp))))
    run.collector.shutdown()
    run.eval_env.close()
    medians = {key: statistics.median(values) for key, values in times.items()}
    medians["cycles"] = run.cfg.scale.cycles_per_epoch
    return medians


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=["pick_and_place", "stack"])
    parser.add_argument("--scales", nargs="+", default=["paper", "small"])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, os.cpu_count() or 1],
                        help="torch thread counts to time the updates at (train.py's torch_threads)")
    args = parser.parse_args()
    low = min(args.threads)
    print(f"machine: {os.cpu_count()} cores; medians of {args.repeats} interleaved repeats; seconds\n")
    print(f"threads: torch intra-op threads throughout; phased: 1 while collecting, {max(args.threads)} while updating "
          "(train.py's schedule)\n")
    print(f"| task | scale | threads | collect / epoch | updates / epoch | evaluation | checkpoint (full buffer) "
          f"| epoch | ratio to {low} thread(s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for task in args.tasks:
        for scale in args.scales:
            m = bench(task, scale, args.repeats, args.threads)
            cycles, fixed = m["cycles"], m["evaluate"] + m["checkpoint"]
            schedules = [*args.threads, "phased"]
            epoch = {t: cycles * (m[f"collect_{t}"] + m[f"update_{t}"]) + fixed for t in schedules}
            for t in schedules:
                print(f"| {task} | {scale} | {t} | {cycles * m[f'collect_{t}']:.1f} | {cycles * m[f'update_{t}']:.1f} "
                      f"| {m['evaluate']:.1f} | {m['checkpoint']:.1f} | {epoch[t]:.1f} | {epoch[t] / epoch[low]:.2f} |",
                      flush=True)


if __name__ == "__main__":
    main()
