"""DDPG as in the paper's code: torchrl's ``DDPGLoss`` plus an action-L2
penalty on the actor and a critic target clipped to the range of returns a
-1/0 reward allows, [-1/(1-gamma), 0]. Also the one rule shared by every
algorithm's update: which loss terms a given update computes and optimises."""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.objectives import DDPGLoss, TD3Loss, ValueEstimators
from torchrl.objectives.value import TD0Estimator


class ClippedTD0Estimator(TD0Estimator):
    """One-step TD target clamped to ``[low, high]``."""

    def __init__(self, *, low: float, high: float, **kwargs):
        super().__init__(**kwargs)
        self.low, self.high = low, high

    def value_estimate(self, tensordict, target_params=None, next_value=None, **kwargs):
        target = super().value_estimate(tensordict, target_params=target_params, next_value=next_value, **kwargs)
        return target.clamp(self.low, self.high)


class DDPGHERLoss(DDPGLoss):
    """``bc_weight > 0`` adds Nair et al.'s (2018) behaviour-cloning term with its Q-filter:
    on demo rows (``from_demo``) where the critic rates the demo action above the
    policy's, ``bc_weight * |pi(s) - a_demo|^2`` (summed over action dimensions,
    averaged over the demo rows); the demonstration then teaches the actor directly,
    not only through the critic. ``bc_q_filter=False`` clones every demo row (TD3+BC's
    term, Fujimoto and Gu 2021): the actor climbs the critic, so the filter passes few
    rows while the critic is young, which is when cloning helps most."""

    def __init__(self, actor_network, value_network, *, gamma: float = 0.98, action_l2: float = 1.0,
                 clip_target: bool = True, bc_weight: float = 0.0, bc_q_filter: bool = True):
        super().__init__(actor_network, value_network, delay_actor=True, delay_value=True)
        if bc_weight < 0:
            raise ValueError(f"algo.bc_weight must be >= 0, got {bc_weight}")
        self.action_l2 = action_l2
        self.clip_target = clip_target
        self.bc_weight = bc_weight
        self.bc_q_filter = bc_q_filter
        self.make_value_estimator(ValueEstimators.TD0, gamma=gamma)

    def make_value_estimator(self, value_type: ValueEstimators = None, **hyperparams):
        if value_type not in (None, ValueEstimators.TD0):
            raise ValueError(f"DDPGHERLoss uses a one-step (TD0) target, got {value_type}")
        gamma = hyperparams.get("gamma", 0.98)
        low, high = (-1.0 / (1.0 - gamma), 0.0) if getattr(self, "clip_target", True) else (-float("inf"), float("inf"))
        self._value_estimator = ClippedTD0Estimator(low=low, high=high, gamma=gamma, value_network=self.actor_critic)
        self._value_estimator.set_keys(
            value=self.tensor_keys.state_action_value,
            reward=self.tensor_keys.reward,
            done=self.tensor_keys.done,
            terminated=self.tensor_keys.terminated,
        )
        self.value_type = ValueEstimators.TD0

    def loss_actor(self, tensordict: TensorDictBase):
        td = tensordict.select(*self.actor_in_keys, *self.value_exclusive_keys, strict=False).detach()
        with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            td = self.actor_network(td)
        with self._cached_detached_value_params.to_module(self.value_network, preserve_module_state=False):
            td = self.value_network(td)
        q = td.get(self.tensor_keys.state_action_value).squeeze(-1)
        action = td.get(self.actor_network.out_keys[0])
        l2 = action.pow(2).mean()
        loss, metadata = -q.mean() + self.action_l2 * l2, {"action_l2": l2.detach()}
        if self.bc_weight > 0 and "from_demo" in tensordict:
            demo = tensordict.get("from_demo").reshape(-1)
            if demo.any():
                bc, accepted = self._filtered_cloning(tensordict[demo], action[demo], q[demo])
                loss = loss + self.bc_weight * bc
                metadata.update(bc_loss=bc.detach(), bc_accepted=accepted)
        return loss, metadata

    def _filtered_cloning(self, demo_rows: TensorDictBase, policy_action: torch.Tensor, policy_q: torch.Tensor):
        """The Q-filtered cloning loss on demo rows, and the share of rows the filter let through."""
        better = self._demo_rated_higher(demo_rows, policy_q) if self.bc_q_filter else torch.ones_like(policy_q, dtype=torch.bool)
        demo_action = demo_rows.get(self.actor_network.out_keys[0])
        bc = ((policy_action - demo_action).pow(2).sum(-1) * better).mean()
        return bc, better.float().mean()

    def _demo_rated_higher(self, demo_rows: TensorDictBase, policy_q: torch.Tensor) -> torch.Tensor:
        """Per demo row, whether the critic rates the demo action above the policy's (the Q-filter)."""
        td = demo_rows.select(*self.value_network.in_keys, strict=False).detach()
        with self._cached_detached_value_params.to_module(self.value_network, preserve_module_state=False):
            demo_q = self.value_network(td).get(self.tensor_keys.state_action_value).squeeze(-1)
        return (demo_q > policy_q).detach()


def cloning_weight(bc_weight: float, half_life: float | None, env_steps: int) -> float:
    """The behaviour-cloning weight after ``env_steps`` agent steps: ``bc_weight``, halved every
    ``half_life`` steps when that is set, so that the demonstration teaches the young actor and
    the critic takes over once the agent's own episodes succeed (the demonstration's own
    successes cap what cloning alone can teach)."""
    if half_life is None:
        return bc_weight
    if half_life <= 0:
        raise ValueError(f"algo.bc_half_life_env_steps must be > 0 or null, got {half_life}")
    return bc_weight * 0.5 ** (env_steps / half_life)


def updates_actor(update_index: int, policy_delay: int = 1) -> bool:
    """Whether update number ``update_index`` moves the actor: every ``policy_delay``-th
    update (TD3's delayed policy updates; 1 = every update)."""
    if policy_delay < 1:
        raise ValueError(f"algo.policy_delay must be >= 1, got {policy_delay}")
    return update_index % policy_delay == 0


def moves_targets(update_index: int, every: int) -> bool:
    """Whether the target networks move (by tau) after update number ``update_index``:
    after every ``every``-th update. The paper code's schedule is ``every = updates_per_cycle``,
    once per cycle after its last update; a 100-step task like stack then backs its values
    up by about one step per epoch, which a smaller ``every`` (with a smaller tau) speeds up."""
    return (update_index + 1) % every == 0


def update_losses(loss_module, batch: TensorDictBase, update_actor: bool = True) -> TensorDictBase:
    """The loss terms of one update. On an update that leaves the actor alone only the
    critic's loss is computed (as TorchRL's sota TD3 does): the actor's would be thrown away."""
    if update_actor:
        return loss_module(batch)
    if isinstance(loss_module, DDPGLoss):
        key, (loss, metadata) = "loss_value", loss_module.loss_value(batch)
    elif isinstance(loss_module, TD3Loss):
        key, (loss, metadata) = "loss_qvalue", loss_module.value_loss(batch)
    else:
        raise TypeError(f"{type(loss_module).__name__} has no critic-only update; use algo.policy_delay=1")
    metadata.pop("td_error", None)  # per sample, for prioritised replay, which this buffer is not
    return TensorDict({key: loss, **metadata}, [])


def total_loss(losses: TensorDictBase) -> torch.Tensor:
    """The sum of the ``loss_*`` terms: one optimiser steps actor and critic together."""
    return sum(value for key, value in losses.items() if key.startswith("loss_"))


def update(loss_module, optimizer, batch: TensorDictBase, update_actor: bool = True) -> TensorDictBase:
    """One gradient step of actor and critic (of the critic alone when ``update_actor`` is False)."""
    losses = update_losses(loss_module, batch, update_actor)
    optimizer.zero_grad()
    total_loss(losses).backward()
    optimizer.step()
    return losses.detach()
