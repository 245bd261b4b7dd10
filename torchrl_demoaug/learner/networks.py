"""Actor and critic: MLPs over normalised observation and goal (3 x 256, ReLU by default)."""

from __future__ import annotations

import torch
from tensordict.nn import NormalParamExtractor, TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.modules import MLP, ProbabilisticActor, TanhNormal, ValueOperator

ACTOR_IN_KEYS = ["observation_norm", "goal_norm"]


class _Concat(nn.Module):
    def __init__(self, net: nn.Module, squash: bool):
        super().__init__()
        self.net = net
        self.squash = squash

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        out = self.net(torch.cat(inputs, dim=-1))
        return torch.tanh(out) if self.squash else out


def make_actor(obs_dim: int, goal_dim: int, action_dim: int, hidden: tuple[int, ...] = (256, 256, 256)) -> TensorDictModule:
    """Deterministic policy ``a = tanh(MLP([obs, goal]))``, writing ``action``."""
    mlp = MLP(in_features=obs_dim + goal_dim, out_features=action_dim, num_cells=list(hidden), activation_class=nn.ReLU)
    return TensorDictModule(_Concat(mlp, squash=True), in_keys=ACTOR_IN_KEYS, out_keys=["action"])


def make_critic(obs_dim: int, goal_dim: int, action_dim: int, hidden: tuple[int, ...] = (256, 256, 256),
                layer_norm: bool = False) -> ValueOperator:
    """``Q(obs, goal, action)``, writing ``state_action_value``.

    ``layer_norm``: a LayerNorm after each hidden layer (before its ReLU), which keeps the
    critic's features bounded when it is updated many times per collected step (Ball et al.
    2023, "Efficient online RL with offline data"); not in the paper code."""
    norm = {"norm_class": nn.LayerNorm, "norm_kwargs": [{"normalized_shape": width} for width in hidden]} if layer_norm else {}
    mlp = MLP(in_features=obs_dim + goal_dim + action_dim, out_features=1, num_cells=list(hidden),
              activation_class=nn.ReLU, **norm)
    return ValueOperator(_Concat(mlp, squash=False), in_keys=[*ACTOR_IN_KEYS, "action"])


def make_stochastic_actor(
    obs_dim: int, goal_dim: int, action_dim: int, hidden: tuple[int, ...] = (256, 256, 256)
) -> ProbabilisticActor:
    """SAC's policy: a tanh-squashed Gaussian over actions (its mode when deterministic)."""
    mlp = MLP(in_features=obs_dim + goal_dim, out_features=2 * action_dim, num_cells=list(hidden),
              activation_class=nn.ReLU)
    params = TensorDictSequential(
        TensorDictModule(_Concat(mlp, squash=False), in_keys=ACTOR_IN_KEYS, out_keys=["params"]),
        TensorDictModule(NormalParamExtractor(), in_keys=["params"], out_keys=["loc", "scale"]),
    )
    return ProbabilisticActor(
        params, in_keys=["loc", "scale"], out_keys=["action"], distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0}, return_log_prob=True,
    )
