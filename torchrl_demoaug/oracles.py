"""Scripted waypoint policies that solve each task from privileged state.

They prove that the physics can be solved (grasping, lifting, stacking), and
serve as a reference policy in tests, benchmarks and the "non-human
demonstration" ablation. Each world follows its own plan of phases: move the
end effector to a point (relative to a block's live position or fixed),
or hold still while the gripper opens or closes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.envs.core import Observation, TaskSimulation
from torchrl_demoaug.envs.layout import ee_position, ee_velocity
from torchrl_demoaug.tasks.base import CUBE_HALF_SIZE, OBJECT_XY_RANGE

OPEN, CLOSE = 1.0, -1.0
GAIN = 20.0  # proportional gain on the end-effector error
VIA_TOLERANCE = 0.025  # way-points that need no precision are passed this close
HOVER = 0.08  # height above a block at which the hand approaches and leaves it
SETTLED_SPEED = 0.05  # m/s
LOST_GRASP_DISTANCE = 0.03  # a held block's centre is within ~1 cm of the end effector


@dataclass
class Move:
    target: Callable[[np.ndarray, np.ndarray], np.ndarray]  # (blocks [n_obj, 3], ee [3]) -> end-effector target
    gripper: float
    tolerance: float = 0.01
    max_steps: int = 15
    holding: int | None = None  # block that must stay in the hand; if it is lost, retry the transport
    retry_offset: int = 0  # phases back to the start of this transport


@dataclass
class Grip:
    gripper: float
    steps: int = 4


Destination = Callable[[np.ndarray], np.ndarray]  # block positions [n_obj, 3] -> where a block must go


def _fixed(point) -> Destination:
    point = np.asarray(point, dtype=float)
    return lambda blocks: point


def _on_top_of(k: int) -> Destination:
    # A hair above contact, so the block is set down rather than pressed in.
    return lambda blocks: blocks[k] + [0.0, 0.0, 2 * CUBE_HALF_SIZE + 0.004]


def transport(k: int, destination: Destination, release: bool) -> list:
    """Grasp block ``k`` where it is, carry it to ``destination`` and optionally let go.

    While carried, the hand aims so that the BLOCK reaches the destination:
    a grasp a little off centre does not shift where the block is put down.
    """

    def carried_to(lift: float):
        return lambda b, ee: destination(b) + [0.0, 0.0, lift] + (ee - b[k])

    def carry_height(b):
        return max(destination(b)[2], CUBE_HALF_SIZE) + 0.06

    phases = [
        Move(lambda b, ee: b[k] + [0.0, 0.0, HOVER], OPEN, tolerance=VIA_TOLERANCE),
        Move(lambda b, ee: b[k], OPEN, tolerance=0.005),
        Grip(CLOSE),
        Move(lambda b, ee: np.array([ee[0], ee[1], carry_height(b)]), CLOSE, VIA_TOLERANCE, holding=k, retry_offset=3),
        Move(lambda b, ee: carried_to(carry_height(b) - destination(b)[2])(b, ee), CLOSE, VIA_TOLERANCE, 20, k, 4),
        Move(carried_to(0.0), CLOSE, tolerance=0.004, holding=k, retry_offset=5),
    ]
    if release:
        phases += [
            Grip(OPEN, steps=3),
            Move(lambda b, ee: np.array([ee[0], ee[1], destination(b)[2] + HOVER]), OPEN, VIA_TOLERANCE),
        ]
    return phases


def _staging_point(block: np.ndarray, avoid: np.ndarray, clearance: float = 0.09) -> np.ndarray:
    """The nearest point to ``block``, inside the object area, at least ``clearance`` from every point in ``avoid``."""
    r = OBJECT_XY_RANGE
    grid = np.stack(np.meshgrid(np.linspace(-r, r, 13), np.linspace(-r, r, 13)), axis=-1).reshape(-1, 2)
    free = np.min(np.linalg.norm(grid[:, None] - avoid[None, :, :2], axis=-1), axis=1) >= clearance
    candidates = grid[free] if free.any() else grid
    best = candidates[np.argmin(np.linalg.norm(candidates - block[:2], axis=1))]
    return np.array([*best, CUBE_HALF_SIZE])


def plan(task_name: str, blocks: np.ndarray, goals: np.ndarray) -> list:
    """The phases that solve one episode, from its initial blocks and goals ([n_obj, 3])."""
    if task_name == "reach":
        return [Move(lambda b, ee: goals[0], OPEN, tolerance=0.005, max_steps=50)]
    if task_name == "push":
        return transport(0, _fixed(goals[0]), release=True)
    if task_name == "pick_and_place":
        return transport(0, _fixed(goals[0]), release=False)
    if task_name == "stack":
        bottom, top = blocks
        phases = []
        # The top block may lie on the bottom one or on the bottom's goal: clear it away first.
        if min(np.linalg.norm(top[:2] - bottom[:2]), np.linalg.norm(top[:2] - goals[0, :2])) < 0.06:
            phases += transport(1, _fixed(_staging_point(top, np.stack([bottom, goals[0]]))), release=True)
        phases += transport(0, _fixed(goals[0]), release=True)
        phases += transport(1, _on_top_of(0), release=True)
        return phases
    raise ValueError(f"no scripted policy for task {task_name!r}")


class ScriptedPolicy:
    """Batched oracle: ``reset`` after the env resets worlds, then ``act`` each step."""

    def __init__(self, sim: TaskSimulation):
        self.sim = sim
        n = sim.num_worlds
        self.plans: list[list] = [[] for _ in range(n)]
        self.phase = np.zeros(n, dtype=int)
        self.phase_steps = np.zeros(n, dtype=int)

    def reset(self, mask: np.ndarray | None = None) -> None:
        blocks = self.sim.object_positions()
        for i in range(self.sim.num_worlds) if mask is None else np.flatnonzero(mask):
            self.plans[i] = plan(self.sim.task.name, blocks[i], self.sim.goals[i])
            self.phase[i] = 0
            self.phase_steps[i] = 0

    def act(self, obs: Observation) -> np.ndarray:
        blocks = self.sim.object_positions()
        ee = ee_position(obs.observation).astype(np.float64)
        speed = np.linalg.norm(ee_velocity(obs.observation), axis=1)
        actions = np.zeros((self.sim.num_worlds, 4))
        for i, phases in enumerate(self.plans):
            actions[i] = self._world_action(i, phases, ee[i], speed[i], blocks[i])
        return actions

    def _world_action(self, i: int, phases: list, ee: np.ndarray, speed: float, blocks: np.ndarray) -> np.ndarray:
        while self.phase[i] < len(phases):
            phase = phases[self.phase[i]]
            if isinstance(phase, Grip):
                done = self.phase_steps[i] >= phase.steps
                command = np.zeros(3)
            else:
                if phase.holding is not None and np.linalg.norm(blocks[phase.holding] - ee) > LOST_GRASP_DISTANCE:
                    self.phase[i] -= phase.retry_offset
                    self.phase_steps[i] = 0
                    continue
                error = phase.target(blocks, ee) - ee
                # Precise way-points also wait for the arm to settle: closing the fingers
                # while it still moves grasps the block off centre.
                settled = phase.tolerance >= VIA_TOLERANCE or speed < SETTLED_SPEED
                reached = np.linalg.norm(error) < phase.tolerance and settled
                done = reached or self.phase_steps[i] >= phase.max_steps
                command = np.clip(GAIN * error, -1.0, 1.0)
            if not done:
                self.phase_steps[i] += 1
                return np.array([*command, phase.gripper])
            self.phase[i] += 1
            self.phase_steps[i] = 0
        # Plan finished: hold still, keeping the last grip command (a held block stays held).
        return np.array([0.0, 0.0, 0.0, phases[-1].gripper])


def run_oracle(task_name: str, num_episodes: int, seed: int = 0, num_worlds: int | None = None) -> float:
    """Success rate of the scripted policy over ``num_episodes`` (success at the final step)."""
    from torchrl_demoaug.tasks import make_task

    n = num_worlds or num_episodes
    sim = TaskSimulation(make_task(task_name), num_worlds=n, seed=seed)
    policy = ScriptedPolicy(sim)
    successes = []
    try:
        while len(successes) < num_episodes:
            obs = sim.reset()
            policy.reset()
            for _ in range(sim.task.max_episode_steps):
                obs = sim.step(policy.act(obs)).obs
            successes.extend(obs.is_success.tolist())
    finally:
        sim.close()
    return float(np.mean(successes[:num_episodes]))
