"""torchrl-demoaug: learn manipulation from a single augmented demonstration."""

from torchrl_demoaug.envs.gym_env import register_gym_envs

register_gym_envs()

__version__ = "0.1.0"
