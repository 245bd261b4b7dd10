"""Running mean / std normalisation of observations and goals (as the paper's code).

The statistics live OUTSIDE the actor and critic, in one module that writes
``observation_norm`` and ``goal_norm`` (and their ``next`` counterparts)
into a tensordict. The loss's target networks therefore always see the
current statistics instead of a lagging copy. The statistics are updated
only from the agent's own episodes: observations as collected, goals as the
learner samples them (after hindsight relabelling, as the HER reference
implementation and the paper's code do), so that the 80% of agent rows that
train on achieved goals are normalised by their own distribution.
"""

from __future__ import annotations

from typing import ClassVar

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import nn


class RunningNormalizer(nn.Module):
    """``clip((clip(x, +-raw_clip) - mean) / std, +-clip)`` with std >= eps."""

    def __init__(self, size: int, eps: float = 0.01, clip: float = 5.0, raw_clip: float = 200.0):
        super().__init__()
        self.eps, self.clip, self.raw_clip = eps, clip, raw_clip
        self.register_buffer("total", torch.zeros(size, dtype=torch.float64))
        self.register_buffer("total_sq", torch.zeros(size, dtype=torch.float64))
        self.register_buffer("count", torch.zeros((), dtype=torch.float64))
        self.register_buffer("mean", torch.zeros(size))
        self.register_buffer("std", torch.ones(size))

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        # Episodes arrive from the CPU storage while the statistics may live on a GPU.
        x = x.to(self.total.device).reshape(-1, x.shape[-1]).clamp(-self.raw_clip, self.raw_clip).double()
        self.total += x.sum(0)
        self.total_sq += (x * x).sum(0)
        self.count += x.shape[0]
        mean = self.total / self.count
        var = (self.total_sq / self.count - mean * mean).clamp(min=self.eps**2)
        self.mean.copy_(mean)
        self.std.copy_(var.sqrt())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x.clamp(-self.raw_clip, self.raw_clip)
        return ((x - self.mean) / self.std).clamp(-self.clip, self.clip)


class ObservationGoalNormalizer(TensorDictModuleBase):
    """Writes normalised ``observation_norm`` / ``goal_norm`` at the root and, when
    present, under ``next`` (the loss's bootstrapped target needs both)."""

    in_keys: ClassVar[list[str]] = ["observation", "desired_goal"]
    out_keys: ClassVar[list[str]] = ["observation_norm", "goal_norm"]

    def __init__(self, obs_dim: int, goal_dim: int, eps: float = 0.01, clip: float = 5.0):
        super().__init__()
        self.obs = RunningNormalizer(obs_dim, eps, clip)
        self.goal = RunningNormalizer(goal_dim, eps, clip)

    def update(self, observation: torch.Tensor, desired_goal: torch.Tensor) -> None:
        """Statistics from agent transitions: their observations, and their goals as the learner samples them."""
        self.obs.update(observation)
        self.goal.update(desired_goal)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict.set("observation_norm", self.obs(tensordict.get("observation")))
        tensordict.set("goal_norm", self.goal(tensordict.get("desired_goal")))
        if ("next", "observation") in tensordict.keys(True):
            tensordict.set(("next", "observation_norm"), self.obs(tensordict.get(("next", "observation"))))
            tensordict.set(("next", "goal_norm"), self.goal(tensordict.get(("next", "desired_goal"))))
        return tensordict
