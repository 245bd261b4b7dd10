"""Learner update speed: torchrl's loss pipeline vs a hand-written PyTorch DDPG update
on the same batch, side by side in one run (results: docs/BENCHMARKS.md).

Both do the same work per update: actor and critic forward and backward with
the action-L2 penalty and the clipped TD0 target, one (fused) Adam step. The torchrl
side is exactly what scripts/train.py runs (DDPGHERLoss over the agent's
TensorDictModules); the plain side uses ``nn.Sequential`` and tensors.

    python benchmarks/bench_learner.py --repeats 7 --updates 50 --batch 256
"""

from __future__ import annotations

import argparse
import copy
import os
import statistics
import time

os.environ.setdefault("RL_WARNINGS", "False")  # the target networks are moved by hand here

import torch
from torch import nn

from torchrl_demoaug.learner.factories import make_optimizer
from torchrl_demoaug.learner.loss import DDPGHERLoss
from torchrl_demoaug.learner.networks import make_actor, make_critic
from torchrl_demoaug.learner.normalizer import ObservationGoalNormalizer

OBS, GOAL, ACT, GAMMA = 19, 3, 4, 0.98


def random_batch(n: int, generator: torch.Generator):
    from tensordict import TensorDict

    def r(*shape):
        return torch.randn(*shape, generator=generator)

    td = TensorDict(
        {
            "observation": r(n, OBS), "desired_goal": r(n, GOAL), "achieved_goal": r(n, GOAL),
            "action": r(n, ACT).tanh(),
            "next": {
                "observation": r(n, OBS), "desired_goal": r(n, GOAL), "achieved_goal": r(n, GOAL),
                "reward": -(torch.rand(n, 1, generator=generator) > 0.3).float(),
                "done": torch.zeros(n, 1, dtype=torch.bool), "terminated": torch.zeros(n, 1, dtype=torch.bool),
            },
        },
        [n],
    )
    normalizer = ObservationGoalNormalizer(OBS, GOAL)
    normalizer.update(td["observation"], td["desired_goal"])
    return normalizer(td)


class TorchRLUpdate:
    def __init__(self):
        self.loss = DDPGHERLoss(make_actor(OBS, GOAL, ACT), make_critic(OBS, GOAL, ACT), gamma=GAMMA)
        params = [*self.loss.actor_network_params.values(True, True), *self.loss.value_network_params.values(True, True)]
        self.optimizer = make_optimizer([{"params": params, "lr": 1e-3}])

    def __call__(self, batch) -> None:
        out = self.loss(batch)
        self.optimizer.zero_grad()
        (out["loss_actor"] + out["loss_value"]).backward()
        self.optimizer.step()


def mlp(inp: int, out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(inp, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(),
                         nn.Linear(256, out))


class PlainUpdate:
    def __init__(self):
        self.actor, self.critic = mlp(OBS + GOAL, ACT), mlp(OBS + GOAL + ACT, 1)
        self.actor_target, self.critic_target = copy.deepcopy(self.actor), copy.deepcopy(self.critic)
        self.optimizer = make_optimizer([{"params": [*self.actor.parameters(), *self.critic.parameters()], "lr": 1e-3}])

    def __call__(self, batch) -> None:
        x = torch.cat([batch["observation_norm"], batch["goal_norm"]], -1)
        x_next = torch.cat([batch["next", "observation_norm"], batch["next", "goal_norm"]], -1)
        with torch.no_grad():
            next_q = self.critic_target(torch.cat([x_next, self.actor_target(x_next).tanh()], -1))
            target = (batch["next", "reward"] + GAMMA * next_q).clamp(-1 / (1 - GAMMA), 0)
        critic_loss = (self.critic(torch.cat([x, batch["action"]], -1)) - target).pow(2).mean()
        action = self.actor(x).tanh()
        q = self.critic(torch.cat([x, action], -1))
        actor_loss = -q.mean() + action.pow(2).mean()
        # the actor's gradient must not move the critic (torchrl detaches its params likewise)
        critic_grads = torch.autograd.grad(critic_loss, list(self.critic.parameters()))
        self.optimizer.zero_grad()
        actor_loss.backward(inputs=list(self.actor.parameters()))
        for p, g in zip(self.critic.parameters(), critic_grads):
            p.grad = g
        self.optimizer.step()


def rate(update, batch, n: int) -> float:
    start = time.perf_counter()
    for _ in range(n):
        update(batch)
    return n / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--updates", type=int, default=50)
    parser.add_argument("--batch", type=int, nargs="+", default=[256, 1024])
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    print(f"torch threads: {args.threads}; medians of {args.repeats} interleaved repeats of {args.updates} updates\n")
    print("| batch | torchrl DDPGHERLoss (updates/s) | hand-written PyTorch (updates/s) | torchrl time / plain time |")
    print("|---|---|---|---|")
    for n in args.batch:
        batch = random_batch(n, torch.Generator().manual_seed(n))
        ours, plain = TorchRLUpdate(), PlainUpdate()
        rate(ours, batch, 5), rate(plain, batch, 5)  # warm-up
        runs = [(rate(ours, batch, args.updates), rate(plain, batch, args.updates)) for _ in range(args.repeats)]
        ratio = statistics.median(p / o for o, p in runs)
        print(f"| {n} | {statistics.median(o for o, _ in runs):.1f} | {statistics.median(p for _, p in runs):.1f} "
              f"| {ratio:.2f} |")


if __name__ == "__main__":
    main()
