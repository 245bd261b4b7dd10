"""The tasks as a batched TorchRL environment.

``PandaEnv(task, num_worlds=N)`` steps N MuJoCo worlds per call; its
tensordicts have batch size ``[N]``. Keys:

- ``observation`` [N, obs_dim] (the episode clock last with ``clock=True``), ``achieved_goal`` / ``desired_goal`` [N, goal_dim] (float32)
- ``is_success`` [N, 1] (bool): every block within its threshold, at every step
- ``unstable`` [N, 1] (bool): the world's physics blew up in this step; it was reset
  and the step is truncated (such transitions should not be learned from)
- ``action`` [N, 4] in [-1, 1]: out-of-range values are clipped, non-finite ones raise;
  a unit gripper action moves the width target 0.2 m x ``gripper_action_scale``
- ``reward`` [N, 1]: 0 on success, -1 otherwise; ``done`` = ``truncated`` at the
  task's fixed episode length; ``terminated`` is always False
- ``pixels`` [N, H, W, 3] (uint8) when ``from_pixels=True`` (every world is rendered)

``randomization`` (a preset's name: none, light, paper_hardware; or a mapping of ranges)
randomises physics, action latency and sensing per world and episode (sim/randomization.py).
``backend`` ("mujoco" or "warp") chooses the physics engine (sim/warp_worlds.py); MuJoCo Warp runs on
``physics_device`` (by default the env's ``device``).
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from torchrl_demoaug.envs.core import Observation, TaskSimulation
from torchrl_demoaug.tasks import Task, make_task


class PandaEnv(EnvBase):
    def __init__(
        self,
        task: str | Task = "push",
        num_worlds: int = 1,
        seed: int | None = None,
        device: str | torch.device = "cpu",
        from_pixels: bool = False,
        camera: str = "front",
        pixels_shape: tuple[int, int] = (240, 320),
        num_threads: int | None = None,
        gripper_action_scale: float = 1.0,
        randomization="none",
        backend: str = "mujoco",
        physics_device: str | torch.device | None = None,
        clock: bool = False,
    ):
        task = make_task(task) if isinstance(task, str) else task
        # MuJoCo Warp steps on the env's device unless told otherwise; C MuJoCo always on the CPU.
        physics_device = torch.device(device if physics_device is None else physics_device)
        self.sim = TaskSimulation(
            task,
            num_worlds=num_worlds,
            seed=seed,
            num_threads=num_threads,
            gripper_action_scale=gripper_action_scale,
            randomization=randomization,
            backend=backend,
            physics_device=str(physics_device),
            clock=clock,
        )
        super().__init__(batch_size=torch.Size([num_worlds]), device=device)
        self.task = task
        self.from_pixels = from_pixels
        self.camera = camera
        self.pixels_shape = tuple(pixels_shape)
        self._make_specs()

    def _make_specs(self) -> None:
        n, sim, dev = self.batch_size, self.sim, self.device
        flag = Categorical(2, shape=(*n, 1), dtype=torch.bool, device=dev)
        observation = {
            "observation": Unbounded((*n, sim.obs_dim), dtype=torch.float32, device=dev),
            "achieved_goal": Unbounded((*n, sim.goal_dim), dtype=torch.float32, device=dev),
            "desired_goal": Unbounded((*n, sim.goal_dim), dtype=torch.float32, device=dev),
            "is_success": flag.clone(),
            "unstable": flag.clone(),
        }
        if self.from_pixels:
            h, w = self.pixels_shape
            observation["pixels"] = Bounded(0, 255, (*n, h, w, 3), dtype=torch.uint8, device=dev)
        self.observation_spec = Composite(observation, shape=n, device=dev)
        self.action_spec = Bounded(-1.0, 1.0, (*n, sim.action_dim), dtype=torch.float32, device=dev)
        self.reward_spec = Unbounded((*n, 1), dtype=torch.float32, device=dev)
        self.done_spec = Composite(
            done=flag.clone(), terminated=flag.clone(), truncated=flag.clone(), shape=n, device=dev
        )

    # -- EnvBase hooks ------------------------------------------------------------------
    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None
        if tensordict is not None and "_reset" in tensordict:
            mask = tensordict.get("_reset").reshape(-1).cpu().numpy()
        obs = self.sim.reset(mask)
        false = np.zeros(self.sim.num_worlds, dtype=bool)
        td = self._observation_td(obs, unstable=false)
        for key in ("done", "terminated", "truncated"):
            td.set(key, self._flag(false))
        return td

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get("action").detach().cpu().numpy()
        result = self.sim.step(action)
        td = self._observation_td(result.obs, unstable=result.unstable)
        td.set("reward", torch.as_tensor(result.reward, device=self.device).unsqueeze(-1))
        td.set("done", self._flag(result.truncated))
        td.set("truncated", self._flag(result.truncated))
        td.set("terminated", self._flag(np.zeros_like(result.truncated)))
        return td

    def _set_seed(self, seed: int | None) -> int | None:
        self.sim.seed(seed)
        return seed

    def random_state(self) -> dict:
        """Where the worlds' random streams stand (``load_random_state`` continues them): for a checkpoint."""
        return self.sim.random_state()

    def load_random_state(self, state: dict) -> None:
        self.sim.load_random_state(state)

    # -- helpers ------------------------------------------------------------------------
    def _flag(self, values: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(values, device=self.device).reshape(*self.batch_size, 1)

    def _observation_td(self, obs: Observation, unstable: np.ndarray) -> TensorDict:
        dev = self.device
        td = TensorDict(
            {
                "observation": torch.as_tensor(obs.observation, device=dev),
                "achieved_goal": torch.as_tensor(obs.achieved_goal, device=dev),
                "desired_goal": torch.as_tensor(obs.desired_goal, device=dev),
                "is_success": self._flag(obs.is_success),
                "unstable": self._flag(unstable),
            },
            batch_size=self.batch_size,
            device=dev,
        )
        if self.from_pixels:
            td.set("pixels", torch.as_tensor(self._render_all(), device=dev))
        return td

    def _render_all(self) -> np.ndarray:
        h, w = self.pixels_shape
        return np.stack([self.sim.render(i, self.camera, w, h) for i in range(self.sim.num_worlds)])

    def render(self, world: int = 0, camera: str | None = None, width: int = 480, height: int = 360) -> np.ndarray:
        """One RGB frame [height, width, 3] of ``world``."""
        return self.sim.render(world, camera or self.camera, width, height)

    def close(self, *, raise_if_closed: bool = True) -> None:
        self.sim.close()
        super().close(raise_if_closed=raise_if_closed)
