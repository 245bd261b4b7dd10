"""The Franka Panda: its joints and actuators, and the task-space controller
that turns a 4-D action (end-effector displacement, gripper-width change)
into joint position targets.

The controller follows panda-gym's action semantics: the end-effector target
is the current position plus ``action[:3] * 0.05`` m (target z >= 0), the
gripper target width is the current width plus ``action[3] * 0.2`` m times
``gripper_action_scale`` (1 in panda-gym; the paper's code stepped its env
with ``action * [1, 1, 1, 0.3]``, i.e. 0.06 m per unit), and the hand points
straight down with its fingers along the world y axis. One damped
least-squares step of differential inverse kinematics, with a null-space pull
towards the neutral posture, maps that target to the seven joint servos.
"""

from __future__ import annotations

import mujoco
import numpy as np

from torchrl_demoaug.sim.addressing import as_index
from torchrl_demoaug.sim.mjcf import ROBOT_PREFIX

ARM_JOINTS = tuple(f"joint{k}" for k in range(1, 8))
FINGER_JOINTS = ("finger_left", "finger_right")
NEUTRAL_ARM_QPOS = np.array([0.0, 0.41, 0.0, -1.85, 0.0, 2.26, 0.79])
EE_SITE = ROBOT_PREFIX + "ee"
MAX_GRIPPER_WIDTH = 0.08
ACTION_DIM = 4
EE_STEP = 0.05  # metres of end-effector target per unit of action (panda-gym)
GRIPPER_STEP = 0.2  # metres of width target per unit of action (panda-gym)


def action_targets(ee_position, gripper_width, action, gripper_step: float):
    """What an action asks for, the same in the sim and on the robot (hardware/env.py): the
    end-effector target ``ee + EE_STEP * a[:3]``, never below the table plane z = 0, and the width
    target ``width + gripper_step * a[3]`` within the fingers' range; ``ee_position [..., 3]``,
    ``gripper_width [...]``, ``action [..., 4]`` (already in [-1, 1])."""
    target = ee_position + action[..., :3] * EE_STEP
    target[..., 2] = np.maximum(target[..., 2], 0.0)
    width = np.minimum(np.maximum(gripper_width + action[..., 3] * gripper_step, 0.0), MAX_GRIPPER_WIDTH)
    return target, width


class Panda:
    """Addresses of the Panda in a composed model and its vectorised controller."""

    ik_damping = 0.01
    nullspace_gain = 0.1

    def __init__(self, model: mujoco.MjModel, gripper_action_scale: float = 1.0):
        if not gripper_action_scale > 0:
            raise ValueError(f"gripper_action_scale must be > 0 (1: panda-gym, 0.3: the paper's code), got {gripper_action_scale}")
        self.gripper_action_scale = gripper_action_scale
        self.ee_step = EE_STEP
        self.gripper_step = GRIPPER_STEP * gripper_action_scale
        def joint(name: str):
            return model.joint(ROBOT_PREFIX + name)

        self.arm_qpos_adr = np.array([joint(n).qposadr[0] for n in ARM_JOINTS])
        self.arm_dof_adr = np.array([joint(n).dofadr[0] for n in ARM_JOINTS])
        self.finger_qpos_adr = np.array([joint(n).qposadr[0] for n in FINGER_JOINTS])
        self.arm_lower = np.array([joint(n).range[0] for n in ARM_JOINTS])
        self.arm_upper = np.array([joint(n).range[1] for n in ARM_JOINTS])
        self.arm_actuators = np.array([model.actuator(ROBOT_PREFIX + n).id for n in ARM_JOINTS])
        self.gripper_actuator = model.actuator(ROBOT_PREFIX + "gripper").id
        self._damping = (self.ik_damping**2) * np.eye(6)
        # The same addresses as slices where consecutive (in the composed model they are): views.
        self._arm_q, self._arm_dof = as_index(self.arm_qpos_adr), as_index(self.arm_dof_adr)
        self._fingers, self._arm_ctrl = as_index(self.finger_qpos_adr), as_index(self.arm_actuators)

    # -- state read-out -----------------------------------------------------------
    def arm_qpos(self, qpos: np.ndarray) -> np.ndarray:
        return qpos[:, self._arm_q]

    def gripper_width(self, qpos: np.ndarray) -> np.ndarray:
        return qpos[:, self._fingers].sum(axis=1)

    @staticmethod
    def ee_velocity(site_jac: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        return (site_jac[:, :3] @ qvel[:, :, None])[:, :, 0]

    # -- reset ----------------------------------------------------------------------
    def neutral_qpos(self, qpos: np.ndarray) -> None:
        """Write the neutral pose (gripper open) into one world's ``qpos``."""
        qpos[self.arm_qpos_adr] = NEUTRAL_ARM_QPOS
        qpos[self.finger_qpos_adr] = MAX_GRIPPER_WIDTH / 2

    def neutral_ctrl(self, ctrl: np.ndarray) -> None:
        ctrl[self.arm_actuators] = NEUTRAL_ARM_QPOS
        ctrl[self.gripper_actuator] = MAX_GRIPPER_WIDTH

    def open_fingers(self, qpos: np.ndarray, ctrl: np.ndarray, width: float) -> None:
        """One world's fingers ``width`` m apart, and held there, in its ``qpos`` and ``ctrl``."""
        qpos[self.finger_qpos_adr] = width / 2
        ctrl[self.gripper_actuator] = width

    # -- control --------------------------------------------------------------------
    def control(
        self,
        action: np.ndarray,
        qpos: np.ndarray,
        site_pos: np.ndarray,
        site_mat: np.ndarray,
        site_jac: np.ndarray,
        ctrl: np.ndarray,
    ) -> None:
        """Write joint and gripper targets for ``action [N, 4]`` (already in [-1, 1]) into ``ctrl [N, nu]``."""
        target, width = action_targets(site_pos, self.gripper_width(qpos), action, self.gripper_step)
        err = np.empty((len(action), 6))
        err[:, :3] = target - site_pos
        # Rotation error to the target pose R* = diag(1, -1, -1) (pointing down, fingers opening
        # along world y: panda-gym's): the vee of the skew part of A = R* R^T, i.e. 0.5 * sum_i
        # (r_i x r*_i) over the columns. With R* diagonal, A[i, j] = R*[i, i] R[j, i], so the
        # three entries are read off R directly (the same numbers as the product, bit for bit).
        r = site_mat
        err[:, 3] = 0.5 * (r[:, 2, 1] - r[:, 1, 2])
        err[:, 4] = 0.5 * (r[:, 2, 0] + r[:, 0, 2])
        err[:, 5] = 0.5 * (-r[:, 0, 1] - r[:, 1, 0])

        # dq = J+ err + (I - J+ J) v with J+ = J^T (J J^T + d^2 I)^-1 and v the null-space pull,
        # folded into one solve: dq = v + J^T (J J^T + d^2 I)^-1 (err - J v). One 6x6 solve per
        # world instead of an inverse and three products: the single-world path pays per call.
        jac = site_jac[:, :, self._arm_dof]  # [N, 6, 7]
        jac_t = jac.transpose(0, 2, 1)
        q = self.arm_qpos(qpos)
        pull = self.nullspace_gain * (NEUTRAL_ARM_QPOS - q)
        residual = err[:, :, None] - jac @ pull[:, :, None]
        dq = pull + (jac_t @ np.linalg.solve(jac @ jac_t + self._damping, residual))[:, :, 0]
        # Clipped by hand: np.clip's dispatch costs more than the two ufuncs on a few rows.
        ctrl[:, self._arm_ctrl] = np.minimum(np.maximum(q + dq, self.arm_lower), self.arm_upper)
        ctrl[:, self.gripper_actuator] = width
