"""Cost of randomised stepping against plain stepping: steps/s of the batched TorchRL env.

    nice -n 10 python benchmarks/bench_randomization.py --batch 64 --threads 2 --repeats 7

Each repeat runs, for every preset in turn (interleaved, so load drifts hit all alike),
one reset plus one full episode of fixed random actions in N worlds; the table gives
medians over repeats and the ratio of each preset's time per step to plain stepping's
(an env built without the option) in the same repeat.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

from torchrl_demoaug.envs import PandaEnv


def episode_rate(env: PandaEnv, actions: list[torch.Tensor]) -> float:
    env.set_seed(0)
    start = time.perf_counter()
    td = env.reset()
    for action in actions:
        td["action"] = action
        td = env.step(td)["next"]
    return len(actions) * env.batch_size[0] / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=["push", "stack"])
    parser.add_argument("--presets", nargs="+", default=["none", "light", "paper_hardware"])
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"N={args.batch} worlds, {args.threads} threads; medians of {args.repeats} interleaved repeats\n")
    print("| task | plain steps/s | " + " | ".join(f"{p} steps/s | {p} cost" for p in args.presets) + " |")
    print("|---|---|" + "---|---|" * len(args.presets))
    for task in args.tasks:
        envs = {"plain": PandaEnv(task, num_worlds=args.batch, seed=0, num_threads=args.threads)}
        for p in args.presets:
            envs[p] = PandaEnv(task, num_worlds=args.batch, seed=0, num_threads=args.threads, randomization=p)
        generator = torch.Generator().manual_seed(0)
        steps = envs["plain"].task.max_episode_steps
        actions = [torch.rand(envs["plain"].action_spec.shape, generator=generator) * 2 - 1 for _ in range(steps)]
        rates: dict[str, list[float]] = {k: [] for k in envs}
        for _ in range(args.repeats):
            for name, env in envs.items():
                rates[name].append(episode_rate(env, actions))
        cells = [f"{statistics.median(rates['plain']):,.0f}"]
        for p in args.presets:
            cost = statistics.median(b / r for b, r in zip(rates["plain"], rates[p]))
            cells += [f"{statistics.median(rates[p]):,.0f}", f"{cost:.3f}x"]
        print(f"| {task} | " + " | ".join(cells) + " |")
        for env in envs.values():
            env.close()
    print("\n'cost': time per step relative to plain stepping (median of the per-repeat ratios).")


if __name__ == "__main__":
    main()
