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


def cloning_updates(updates: int, passes: float | None, demo_rows: int, batch_size: int) -> int:
    """How many cloning steps a run takes: ``updates``, or, when ``passes`` is set, as many batches
    as ``passes`` times the demo buffer's rows (``algo.bc_pretrain_passes``): a buffer of
    half-length episodes (push, pick-and-place: 50 steps against stack's 100) is fitted as often
    in half the steps."""
    if passes is None:
        return updates
    if updates:
        raise ValueError(f"algo.bc_pretrain_updates={updates} and algo.bc_pretrain_passes={passes} both size the "
                         "cloning: set one of them (the other to 0 / null)")
    if isinstance(passes, bool) or not isinstance(passes, int | float) or passes <= 0:
        raise ValueError(f"algo.bc_pretrain_passes={passes!r} must be a number > 0 (or null: algo.bc_pretrain_updates)")
    return round(passes * demo_rows / batch_size)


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
    # The statistics stay fixed while the actor is fitted: every row is normalised once, and the
    # actor's module is called on plain tensors, not a TensorDict built for every batch.
    action_key = agent.actor.out_keys[0]
    with torch.no_grad():
        rows = agent.normalizer(rows.select("observation", "desired_goal", action_key).to(device))
    inputs = [rows.get(key) for key in agent.actor.in_keys]
    targets = rows.get(action_key)
    optimizer = torch.optim.Adam(agent.actor.parameters(), lr=lr)
    generator = torch.Generator().manual_seed(seed)
    recent = []
    for _ in range(updates):
        index = torch.randint(rows.shape[0], (batch_size,), generator=generator).to(device)
        predicted = agent.actor.module(*(tensor[index] for tensor in inputs))
        loss = (predicted - targets[index]).pow(2).sum(-1).mean()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        recent = [*recent[-99:], loss.item()]
    return sum(recent) / len(recent) if recent else float("nan")
