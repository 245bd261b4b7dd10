"""What a user would pick instead: Stable-Baselines3 DDPG + HER on the project's Gymnasium push.

    pip install -e ".[sb3]"
    python benchmarks/bench_sb3.py --out ~/runs/push/push_sb3_ddpg_her/seed0 --seed 0 --max-seconds 3600

Trains SB3's DDPG with its HerReplayBuffer on ``torchrl_demoaug/PandaPush-v0``
(panda-gym's semantics: gripper scale 1) with the paper's hyperparameters as
far as SB3 has them, and writes a run directory like train.py's:
``metrics.csv`` (one row per evaluation: 40 deterministic episodes scored at
their last step, env steps, episodes, wall clock), ``train_config.yaml`` and
``provenance.json``, so ``scripts/results.py`` files it and ``scripts/plot.py``
draws it beside the project's runs (on the wall-clock axis: SB3 updates on
one process, the way a user runs it).

The paper's settings in SB3's terms:
- 3 x 256 ReLU actor and critic, Adam 1e-3, gamma 0.98, HER "future" with k 4;
- the paper's schedule of 40 updates of 1024 (4 workers x 256) per 64
  episodes: ``batch_size`` 1024, 5 gradient steps every 8 episodes;
- its soft target update (tau 0.05 once per 40 updates) as SB3's per-update
  polyak step: tau = 1 - 0.95 ** (1 / 40);
- exploration: Gaussian noise 0.2 on the action. SB3 has no share of
  uniformly random actions (the paper: 30%) and no observation normaliser for
  a HER buffer; both are left out, and said so in the results.
Stops at ``--success`` on ``--consecutive`` evaluations in a row (the results
runs' rule), at ``--max-env-steps``, or after ``--max-seconds`` (then "cut").
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from omegaconf import OmegaConf

try:
    from stable_baselines3 import DDPG, HerReplayBuffer
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise
except ImportError as error:  # an optional extra: say how to get it
    raise SystemExit(f'{error}: this benchmark needs Stable-Baselines3: pip install -e ".[sb3]"') from None

import torchrl_demoaug  # noqa: F401  (registers the Gymnasium ids)
from torchrl_demoaug.envs.gym_env import GYM_IDS
from torchrl_demoaug.learner.provenance import RunProvenance

COLUMNS = ("epoch", "eval_success", "train_success", "env_steps", "episodes", "wall_clock_s")
PAPER_EPISODES_PER_UPDATE_ROUND = 8  # 40 updates per 64 episodes = 5 per 8
PAPER_UPDATES_PER_ROUND = 5
PAPER_TAU = 1 - 0.95 ** (1 / 40)  # 0.05 once per 40 updates, spread over each of them


def evaluate(model, env: gym.Env, episodes: int, seed: int) -> float:
    """Share of ``episodes`` deterministic episodes solved at their last step."""
    solved = 0
    for k in range(episodes):
        obs, info = env.reset(seed=seed + k)
        truncated = False
        while not truncated:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, _, truncated, info = env.step(action)
        solved += bool(info["is_success"])
    return solved / episodes


class EvaluateAndStop(BaseCallback):
    """Every ``every`` env steps: evaluate, append a metrics row, and stop by the results runs' rule."""

    def __init__(self, args, run_dir: Path, provenance: RunProvenance, eval_env: gym.Env):
        super().__init__()
        self.args, self.run_dir, self.provenance, self.eval_env = args, run_dir, provenance, eval_env
        self.rows: list[dict] = []
        self.started = time.perf_counter()
        self.stop_reason: str | None = None

    def _on_step(self) -> bool:
        at_budget = self.num_timesteps >= self.args.max_env_steps
        if self.num_timesteps % self.args.eval_every and not at_budget:
            return True
        wall_clock = time.perf_counter() - self.started
        success = evaluate(self.model, self.eval_env, self.args.eval_episodes, 10_000 * (len(self.rows) + 1))
        steps = self.num_timesteps
        row = {"epoch": len(self.rows), "eval_success": success, "train_success": float("nan"), "env_steps": steps,
               "episodes": steps // self.eval_env.unwrapped.task.max_episode_steps,
               "wall_clock_s": round(wall_clock, 2)}
        self.rows.append(row)
        with (self.run_dir / "metrics.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, COLUMNS)
            writer.writeheader()
            writer.writerows(self.rows)
        self.provenance.epoch_done(row["epoch"])
        print(f"env steps {steps:,}: eval success {success:.3f} ({wall_clock:.0f} s)", flush=True)
        recent = [r["eval_success"] for r in self.rows[-self.args.consecutive :]]
        if len(recent) == self.args.consecutive and min(recent) >= self.args.success:
            self.stop_reason = f"eval success >= {self.args.success} on {self.args.consecutive} evaluations in a row"
        elif at_budget:
            self.stop_reason = f"env-step budget {self.args.max_env_steps} reached"
        if wall_clock >= self.args.max_seconds:
            return False  # stopped from outside the rule: the record is "cut"
        return self.stop_reason is None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="the run directory to write")
    parser.add_argument("--task", default="push", choices=sorted(set(GYM_IDS) - {"reach"}))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-every", type=int, default=64_000, help="env steps between evaluations (the paper's epoch)")
    parser.add_argument("--eval-episodes", type=int, default=40)
    parser.add_argument("--success", type=float, default=0.9)
    parser.add_argument("--consecutive", type=int, default=3)
    parser.add_argument("--max-env-steps", type=int, default=2_500_000)
    parser.add_argument("--max-seconds", type=float, default=3600.0)
    parser.add_argument("--torch-threads", type=int, default=1)
    args = parser.parse_args()
    if args.eval_every % 50:
        raise SystemExit(f"--eval-every must be a whole number of 50-step episodes, got {args.eval_every}")
    run_dir = args.out.expanduser()
    if (run_dir / "metrics.csv").exists():
        raise SystemExit(f"{run_dir} already holds a run; pick another --out")
    run_dir.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(args.torch_threads)

    config = {"name": f"{args.task}_sb3_ddpg_her", "seed": args.seed, "env": {"task": args.task},
              "demo": {"source": "none"}, "sb3": vars(args) | {"out": str(run_dir)}}
    OmegaConf.save(OmegaConf.create(config), run_dir / "train_config.yaml")
    provenance = RunProvenance(run_dir, "cpu", resuming=False, torch_threads=args.torch_threads)

    env = gym.make(GYM_IDS[args.task])
    model = DDPG(
        "MultiInputPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=1_000_000,
        learning_starts=1_000,
        batch_size=1024,
        tau=PAPER_TAU,
        gamma=0.98,
        train_freq=(PAPER_EPISODES_PER_UPDATE_ROUND, "episode"),
        gradient_steps=PAPER_UPDATES_PER_ROUND,
        action_noise=NormalActionNoise(np.zeros(4), 0.2 * np.ones(4)),
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
        policy_kwargs={"net_arch": [256, 256, 256]},
        seed=args.seed,
        device="cpu",
    )
    callback = EvaluateAndStop(args, run_dir, provenance, gym.make(GYM_IDS[args.task]))
    model.learn(total_timesteps=args.max_env_steps, callback=callback)
    if callback.stop_reason is not None:
        provenance.finish(callback.stop_reason)
    print(f"{run_dir}: {callback.stop_reason or 'cut at --max-seconds'}")


if __name__ == "__main__":
    main()
