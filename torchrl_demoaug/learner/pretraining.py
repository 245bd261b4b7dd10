"""Behaviour cloning before the first episode: the actor starts from the demo buffer.

Cloning during training (``algo.bc_weight``) shares every update with the critic's pull, so
for its first epochs an actor trained on stack's buffer that way succeeds in none of its
episodes; fitted to the buffer alone first, the same actor starts where cloning leaves it
(measured: docs/RESULTS.md, "Quick recipe"). The normaliser's statistics are fitted to the
demo episodes first (they otherwise come from the agent's own, which do not exist yet) and
go on accumulating the agent's episodes from there.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase

from torchrl_demoaug.learner.agent import Agent


def clone_demonstrations(agent: Agent, demos: TensorDictBase, updates: int, batch_size: int, lr: float,
                         seed: int) -> float:
    """Fit ``agent``'s normaliser to ``demos [E, T]`` and, for ``updates`` Adam steps at ``lr``,
    its actor to their actions (squared error summed over the action, as ``algo.bc_weight``'s
    term); the mean loss of the last 100 steps."""
    if updates < 0 or lr <= 0:
        raise ValueError(f"algo.bc_pretrain_updates={updates} must be >= 0 and algo.bc_pretrain_lr={lr} > 0")
    rows = demos.reshape(-1)
    if updates and rows.shape[0] == 0:
        raise ValueError("algo.bc_pretrain_updates > 0 needs demo episodes: choose a demo source (demo=human)")
    agent.normalizer.update(rows["observation"], rows["desired_goal"])
    device = next(agent.actor.parameters()).device
    optimizer = torch.optim.Adam(agent.actor.parameters(), lr=lr)
    generator = torch.Generator().manual_seed(seed)
    action_key = agent.actor.out_keys[0]
    recent = []
    for _ in range(updates):
        index = torch.randint(rows.shape[0], (batch_size,), generator=generator)
        batch = agent.normalizer(rows[index].select("observation", "desired_goal", action_key).to(device))
        target = batch.get(action_key)
        predicted = agent.actor(batch.exclude(action_key)).get(action_key)
        loss = (predicted - target).pow(2).sum(-1).mean()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        recent = [*recent[-99:], loss.item()]
    return sum(recent) / len(recent) if recent else float("nan")
