"""The project's MuJoCo sim as the robot: the same driver interface, with simulated time.

It drives world 0 of a ``TaskSimulation`` with the sim's own controller
(robot.Panda): each control step the action that points at the driver's
target is applied, so a target within 5 cm is what the sim's policy action
would ask for. Together with the simulated camera this is the full digital
twin: blocks are really pushed and grasped, and perception closes the loop.
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.envs.core import CONTROL_PERIOD, TaskSimulation
from torchrl_demoaug.hardware.robot_driver import RobotError, RobotState
from torchrl_demoaug.perception.transforms import make_transform
from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH, Panda
from torchrl_demoaug.sim.mjcf import ROBOT_PREFIX

AT_TARGET = 0.002  # metres: closer than this and slower than STILL counts as arrived
STILL = 0.005  # m/s
GRIPPER_SETTLED = 0.002  # metres


class MujocoDriver:
    def __init__(self, sim: TaskSimulation):
        if sim.num_worlds != 1:
            raise ValueError(f"the sim driver drives one world, got {sim.num_worlds}")
        self.sim = sim
        self.control_period = CONTROL_PERIOD
        self.base_in_world = sim.worlds.datas[0].xpos[sim.model.body(ROBOT_PREFIX + "link0").id].copy()
        self._target = sim.worlds.site_pos[0].copy()
        self._gripper_target = float(sim.robot.gripper_width(sim.worlds.qpos)[0])

    def _ee_world(self) -> np.ndarray:
        return self.sim.worlds.site_pos[0]

    def _width(self) -> float:
        return float(self.sim.robot.gripper_width(self.sim.worlds.qpos)[0])

    def read_state(self) -> RobotState:
        worlds = self.sim.worlds
        rotation = worlds.site_mat[0]
        position = worlds.site_pos[0] - self.base_in_world
        velocity = Panda.ee_velocity(worlds.site_jac, worlds.qvel)[0]
        return RobotState(make_transform(rotation, position), velocity, self._width(), float(worlds.datas[0].time))

    def move_ee(self, position: np.ndarray) -> None:
        self._target = np.asarray(position, dtype=np.float64) + self.base_in_world

    def move_gripper(self, width: float) -> None:
        self._gripper_target = float(np.clip(width, 0.0, MAX_GRIPPER_WIDTH))

    def is_moving(self) -> bool:
        state = self.read_state()
        away = np.linalg.norm(self._target - self._ee_world()) > AT_TARGET
        moving = np.linalg.norm(state.ee_velocity) > STILL
        # A grasped block stops the fingers short of their target: settled counts as done.
        gripper_settling = abs(self._gripper_target - self._width()) > GRIPPER_SETTLED and self._fingers_moving()
        return bool(away or moving or gripper_settling)

    def _fingers_moving(self) -> bool:
        qvel = self.sim.worlds.qvel[0]
        finger_dofs = [self.sim.model.joint(ROBOT_PREFIX + n).dofadr[0] for n in ("finger_left", "finger_right")]
        return bool(np.abs(qvel[finger_dofs]).max() > STILL)

    def advance(self, period: float) -> float:
        steps = max(1, round(period / self.control_period))
        for _ in range(steps):
            ee, width = self._ee_world(), self._width()
            action = np.empty((1, 4))
            action[0, :3] = np.clip((self._target - ee) / self.sim.robot.ee_step, -1.0, 1.0)
            action[0, 3] = np.clip((self._gripper_target - width) / self.sim.robot.gripper_step, -1.0, 1.0)
            if self.sim.step(action).unstable[0]:
                raise RobotError("the simulation became unstable (and reset its world)")
        return steps * self.control_period

    def hold(self) -> None:
        self._target = self._ee_world().copy()

    def recover(self) -> None:
        """Nothing to clear: the sim has no error state that outlives the step that raised it."""

    def close(self) -> None:
        """The sim belongs to whoever made it (the twin), which closes it."""
