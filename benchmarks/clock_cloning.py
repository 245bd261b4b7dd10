"""A preset's actor cloned on its own demo buffer, before any episode of its own, with and without
the episode clock (env.clock): its deterministic success over fresh episodes (docs/RESULTS.md, "Stack").

    python benchmarks/clock_cloning.py --preset stack_quick_shaped --seeds 0 1 --episodes 200

The demo buffer is made once per clock setting from the same draws (the clock changes no physics),
then each seed clones a fresh actor as train.py does before its first episode (``algo.bc_pretrain_updates``).
"""

import argparse
import functools
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir

from torchrl_demoaug.learner.agent import make_agent
from torchrl_demoaug.learner.demo_sources import initial_demo_episodes
from torchrl_demoaug.learner.evaluation import evaluate
from torchrl_demoaug.learner.factories import make_demo_simulation, make_panda_env
from torchrl_demoaug.learner.pretraining import clone_demonstrations

CONF = Path(__file__).resolve().parents[1] / "conf"

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("--preset", default="stack_quick_shaped")
parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
parser.add_argument("--episodes", type=int, default=200, help="evaluation episodes per cloned actor")
parser.add_argument("--updates", type=int, default=None, help="cloning updates (default: the preset's)")
args = parser.parse_args()

rows = []
for clock in (False, True):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("train", overrides=[f"+exp={args.preset}", f"env.clock={clock}", "seed=0"])
    updates = args.updates or cfg.algo.bc_pretrain_updates
    demos = initial_demo_episodes(cfg.demo, cfg.env, functools.partial(make_demo_simulation, cfg), cfg.seed)
    for seed in args.seeds:
        torch.manual_seed(seed)
        env = make_panda_env(cfg, args.episodes, seed + 10_000)
        agent = make_agent(env.observation_spec["observation"].shape[-1], env.observation_spec["desired_goal"].shape[-1],
                           env.action_spec.shape[-1], cfg.algo)
        start = time.perf_counter()
        loss = clone_demonstrations(agent, demos, updates, cfg.scale.batch_size, cfg.algo.bc_pretrain_lr, seed)
        seconds = time.perf_counter() - start
        rows.append((clock, seed, demos.shape[0], updates, loss, evaluate(env, agent.policy), seconds))
        env.close()
        print(rows[-1], flush=True)

print(f"\n{args.preset}: cloned actors, {args.episodes} evaluation episodes each\n")
print("| env.clock | seed | demo episodes | cloning updates | final cloning loss | success | cloning (s) |")
print("|---|---|---|---|---|---|---|")
for clock, seed, episodes, updates, loss, success, seconds in rows:
    print(f"| {str(clock).lower()} | {seed} | {episodes} | {updates} | {loss:.4f} | {success:.3f} | {seconds:.0f} |")
