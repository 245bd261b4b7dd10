"""The agent: normaliser, actor, critic, and the policies built from them."""

from __future__ import annotations

from dataclasses import dataclass

from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.modules import ValueOperator

from torchrl_demoaug.learner.exploration import GaussianAndRandomActions
from torchrl_demoaug.learner.networks import make_actor, make_critic, make_stochastic_actor
from torchrl_demoaug.learner.normalizer import ObservationGoalNormalizer


@dataclass
class Agent:
    normalizer: ObservationGoalNormalizer
    actor: TensorDictModule
    critic: ValueOperator
    exploration: GaussianAndRandomActions | None  # None: the actor explores by sampling (SAC)

    @property
    def policy(self) -> TensorDictSequential:
        """Deterministic: normalise, act (evaluation, deployment)."""
        return TensorDictSequential(self.normalizer, self.actor)

    @property
    def exploration_policy(self) -> TensorDictSequential:
        """What the collector runs: normalise, act, add exploration noise."""
        if self.exploration is None:
            return TensorDictSequential(self.normalizer, self.actor)
        return TensorDictSequential(self.normalizer, self.actor, self.exploration)

    def to(self, device) -> Agent:
        for module in (self.normalizer, self.actor, self.critic):
            module.to(device)
        return self


def make_agent(obs_dim: int, goal_dim: int, action_dim: int, cfg) -> Agent:
    hidden = tuple(cfg.hidden)
    stochastic = cfg.name == "sac"
    return Agent(
        normalizer=ObservationGoalNormalizer(obs_dim, goal_dim, eps=cfg.norm_eps, clip=cfg.norm_clip),
        actor=(make_stochastic_actor if stochastic else make_actor)(obs_dim, goal_dim, action_dim, hidden),
        # .get: a run saved before the option existed (its policy loaded from the checkpoint) had it off.
        critic=make_critic(obs_dim, goal_dim, action_dim, hidden, layer_norm=cfg.get("critic_layer_norm", False)),
        exploration=None if stochastic else GaussianAndRandomActions(cfg.noise_sigma, cfg.random_action_share),
    )
