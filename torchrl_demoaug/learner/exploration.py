"""The paper's exploration: Gaussian noise on the action, and a share of
actions replaced by uniformly random ones. Off in deterministic mode
(evaluation), as torchrl's own exploration modules."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs.utils import ExplorationType, exploration_type


class GaussianAndRandomActions(TensorDictModuleBase):
    # Draws from torch's global generator (seeded by the run, saved in checkpoints): a
    # private torch.Generator would not survive the pickling of multi-process collection.
    def __init__(self, sigma: float = 0.2, random_share: float = 0.3, action_key: str = "action"):
        super().__init__()
        if sigma < 0 or not 0.0 <= random_share <= 1.0:
            raise ValueError(f"need sigma >= 0 and random_share in [0, 1], got {sigma}, {random_share}")
        self.sigma, self.random_share = sigma, random_share
        self.action_key = action_key
        self.in_keys = [action_key]
        self.out_keys = [action_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if exploration_type() in (ExplorationType.DETERMINISTIC, ExplorationType.MODE, ExplorationType.MEAN):
            return tensordict
        action = tensordict.get(self.action_key)
        noisy = (action + self.sigma * torch.randn_like(action)).clamp(-1.0, 1.0)
        random = torch.rand_like(action) * 2 - 1
        replace = torch.rand(action.shape[:-1] + (1,), device=action.device) < self.random_share
        tensordict.set(self.action_key, torch.where(replace, random, noisy))
        return tensordict
