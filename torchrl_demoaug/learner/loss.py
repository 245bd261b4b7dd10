"""DDPG as in the paper's code: torchrl's ``DDPGLoss`` plus an action-L2
penalty on the actor and a critic target clipped to the range of returns a
-1/0 reward allows, [-1/(1-gamma), 0]. Also the one rule shared by every
algorithm's update: which loss terms a given update optimises."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.objectives import DDPGLoss, ValueEstimators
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
    def __init__(self, actor_network, value_network, *, gamma: float = 0.98, action_l2: float = 1.0,
                 clip_target: bool = True):
        super().__init__(actor_network, value_network, delay_actor=True, delay_value=True)
        self.action_l2 = action_l2
        self.clip_target = clip_target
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
        return -q.mean() + self.action_l2 * l2, {"action_l2": l2.detach()}


def update_loss(losses: TensorDictBase, update_index: int, policy_delay: int = 1) -> torch.Tensor:
    """The sum of the ``loss_*`` terms to back-propagate in update number ``update_index``.

    The actor's term is left out except on every ``policy_delay``-th update
    (TD3's delayed policy updates; 1 = every update). Its parameters then get
    no gradient at all, so Adam leaves them, and their moments, untouched.
    """
    if policy_delay < 1:
        raise ValueError(f"algo.policy_delay must be >= 1, got {policy_delay}")
    update_actor = update_index % policy_delay == 0
    return sum(value for key, value in losses.items() if key.startswith("loss_") and (update_actor or key != "loss_actor"))
