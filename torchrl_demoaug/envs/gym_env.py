"""The tasks as Gymnasium goal-conditioned envs (for Stable-Baselines3 and friends).

Registered on ``import torchrl_demoaug`` as ``torchrl_demoaug/PandaPush-v0``,
``torchrl_demoaug/PandaPickAndPlace-v0`` and ``torchrl_demoaug/PandaStack-v0``.
Observations are dicts (``observation``, ``achieved_goal``, ``desired_goal``);
``compute_reward`` is vectorised, as HER replay buffers expect.
"""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from torchrl_demoaug.envs.core import Observation, TaskSimulation
from torchrl_demoaug.tasks import make_task

GYM_IDS = {
    "reach": "torchrl_demoaug/PandaReach-v0",
    "push": "torchrl_demoaug/PandaPush-v0",
    "pick_and_place": "torchrl_demoaug/PandaPickAndPlace-v0",
    "stack": "torchrl_demoaug/PandaStack-v0",
}


class PandaGoalEnv(gym.Env):
    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task: str = "push", render_mode: str | None = None, camera: str = "front", randomization="none"):
        self.task = make_task(task)
        # randomization: as PandaEnv's (sim/randomization.py); gym.make(id, randomization="light").
        self.sim = TaskSimulation(self.task, num_worlds=1, randomization=randomization)
        self.render_mode = render_mode
        self.camera = camera
        box = lambda n: spaces.Box(-np.inf, np.inf, shape=(n,), dtype=np.float32)
        self.observation_space = spaces.Dict(
            observation=box(self.sim.obs_dim), achieved_goal=box(self.sim.goal_dim), desired_goal=box(self.sim.goal_dim)
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.sim.action_dim,), dtype=np.float32)

    @staticmethod
    def _as_dict(obs: Observation) -> dict:
        return {
            "observation": obs.observation[0],
            "achieved_goal": obs.achieved_goal[0],
            "desired_goal": obs.desired_goal[0],
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.sim.seed(seed)
        obs = self.sim.reset()
        return self._as_dict(obs), {"is_success": bool(obs.is_success[0])}

    def step(self, action):
        result = self.sim.step(np.asarray(action, dtype=np.float64).reshape(1, -1))
        info = {"is_success": bool(result.obs.is_success[0]), "unstable": bool(result.unstable[0])}
        return self._as_dict(result.obs), float(result.reward[0]), False, bool(result.truncated[0]), info

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        return self.task.compute_reward(np.asarray(achieved_goal), np.asarray(desired_goal))

    def render(self):
        return self.sim.render(0, self.camera)

    def close(self):
        self.sim.close()


def register_gym_envs() -> None:
    for task, env_id in GYM_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="torchrl_demoaug.envs.gym_env:PandaGoalEnv", kwargs={"task": task})
