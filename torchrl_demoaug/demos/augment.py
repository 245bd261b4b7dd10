"""One demonstration in, many successful episodes out (the paper's eq. 1-4).

For a new episode's block starts and goals, the demonstration's waypoints
are rescaled per axis and per segment so that the recorded start lands on
the new start and the recorded goal on the new goal (eq. 1-3), and stretched
over the episode's steps. A proportional controller tracks that path with
Ornstein-Uhlenbeck noise added to its actions (eq. 4). Episodes run in
lockstep in the batched env; only those that end in success are kept.
docs/DEMOS.md gives the equations, the bounds and every place where this
differs from the authors' code.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np
import torch
from tensordict import TensorDict

from torchrl_demoaug.demos.behind import (
    ARRIVED,
    OVER_BLOCK,
    push_schedule,
    pushed_offsets,
    pushes_from_behind,
    steered,
    turned,
)
from torchrl_demoaug.demos.buffer import load_demo_buffer, save_demo_buffer
from torchrl_demoaug.demos.convert import episode_to_demonstration
from torchrl_demoaug.demos.drag import drag_steps, drags, steered_drag
from torchrl_demoaug.demos.failures import FailureReport, failure_reasons
from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.demos.noise import AUTHORS_NOISE, NoiseRanges, OUNoise, Rngs
from torchrl_demoaug.demos.tracking import GRIPPER_DELAY_STEPS, PAPER_TRACKING, Tracking, track
from torchrl_demoaug.envs.core import Observation, TaskSimulation
from torchrl_demoaug.envs.layout import block_position, block_tilt, ee_position, gripper_width
from torchrl_demoaug.robot import ACTION_DIM
from torchrl_demoaug.tasks import make_task

__all__ = [
    "MAX_SCALE",
    "DemoAugmenter",
    "DemoFollower",
    "NoiseRanges",
    "OUNoise",
    "Tracking",
    "augmenter_for",
    "axis_maps",
    "episode_to_demonstration",
    "generate",
    "load_demo_buffer",
    "rescale",
    "save_demo_buffer",
    "stack_episodes",
    "track",
]

# Bound on the per-axis scale |a| of eq. 1: when the recorded start and goal
# nearly coincide on an axis, a new span would otherwise blow the path up.
# 3 is the largest scale the shipped demos need (stack, y: recorded span 0.1 m,
# new span up to 0.3 m), so for them the bound never bites.
MAX_SCALE = 3.0
# Spans shorter than this (metres) count as "start and goal coincide": a = 1.
COINCIDENT_SPAN = 1e-6
# A recorded width below this holds the block (the fingers stop on a 4 cm block; the recording
# commands 0). The detour around the top block eases back over this share of the drag beyond
# where it passes the block, and fades in and out over this share of the drag's ends.
CLOSED_WIDTH = 0.01
DETOUR_WIDTH = 0.35
DETOUR_ENDS = 0.15
# Most steps an episode's path may be held back for the hand to arrive before the fingers close:
# the recordings end with 5-10 steps of the placed block at rest to spend.
MAX_WAIT = 5
# With ``tracking.open_at_once``, a path this much wider than the fingers (metres) opens them fully;
# fingers already at the path's width (open, or stopped on a block) are left to the gain.
OPENING = 0.002


# -- eq. 1-3: the path for a new episode ------------------------------------------
def axis_maps(demo: Demonstration, object_starts: np.ndarray, goals: np.ndarray, max_scale: float = MAX_SCALE):
    """Per-block, per-axis linear maps ``p_gen = a * p_rec + b``: ``a, b [N, n_obj, 3]``.

    ``a = (gen_goal - gen_start) / (rec_goal - rec_start)`` (eq. 1), 1 where the
    recorded span is below COINCIDENT_SPAN, clipped to ``[-max_scale, max_scale]``;
    ``b = gen_start - a * rec_start`` (eq. 2), so the start is always hit exactly
    and the goal exactly whenever ``|a|`` is within the bound.
    """
    object_starts = np.asarray(object_starts, dtype=np.float64)
    goals = np.asarray(goals, dtype=np.float64)
    expected = (len(demo.object_starts), 3)
    if object_starts.shape[1:] != expected or goals.shape != object_starts.shape:
        raise ValueError(
            f"object_starts and goals must be [N, {expected[0]}, 3], got {object_starts.shape}, {goals.shape}"
        )
    recorded_span = demo.goals - demo.object_starts
    coincident = np.abs(recorded_span) < COINCIDENT_SPAN
    a = np.where(coincident, 1.0, (goals - object_starts) / np.where(coincident, 1.0, recorded_span))
    a = np.clip(a, -max_scale, max_scale)
    b = object_starts - a * demo.object_starts
    return a, b


def _frames_for_steps(n_frames: int, n_steps: int, path_share: float = 1.0) -> np.ndarray:
    """Recording frame used as the target of each step: the whole recording stretched over the
    episode's first ``path_share`` of steps (at least 2), its last frame held over the rest."""
    if n_steps < 2:
        raise ValueError(f"an episode needs at least 2 steps, got {n_steps}")
    path_steps = max(2, min(n_steps, round(path_share * n_steps)))
    # First frame at step 0, last frame at the path's last step (round half up).
    played = np.floor(np.arange(path_steps) * (n_frames - 1) / (path_steps - 1) + 0.5).astype(np.int64)
    return np.concatenate([played, np.full(n_steps - path_steps, n_frames - 1, dtype=np.int64)])


def _segment_plan(demo: Demonstration, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each selected frame: which block's map applies, and on which axes ``[S, 3]`` it rescales.

    push: x, y. pick-and-place: x, y, and z from "z_start" on (the lift
    before it is kept as recorded). stack: x, y with block 0's map before
    "switch" and block 1's from it on.
    """
    block = np.zeros(len(frames), dtype=np.int64)
    rescaled = np.zeros((len(frames), 3), dtype=bool)
    rescaled[:, :2] = True
    if demo.task == "pick_and_place":
        rescaled[:, 2] = frames >= demo.segments["z_start"]
    elif demo.task == "stack":
        block[frames >= demo.segments["switch"]] = 1
    return block, rescaled


def detour(demo: Demonstration, frames: np.ndarray, position: np.ndarray, object_starts: np.ndarray,
           clearance: float) -> np.ndarray:
    """``position [N, S, 3]`` with stack's drag bent around the top block: the recording drags the
    bottom block along the table to its goal, through the top block wherever the task put it near
    that line (docs/BENCHMARKS.md). Where the drag passes the top block's centre closer than
    ``clearance``, the hand's path is pushed sideways, away from the top block, by what is
    missing, most where it passes the block and not at all at the drag's ends (its start and goal
    stay as the rescale put them). Other tasks: unchanged."""
    if demo.task != "stack" or clearance <= 0:
        return position
    closed = np.flatnonzero(demo.waypoints[: demo.segments["switch"], 3] < CLOSED_WIDTH)
    if len(closed) < 2:
        return position
    carry = (frames >= closed[0]) & (frames <= closed[-1])
    if carry.sum() < 2:
        return position
    path = position[:, carry, :2]  # [N, C, 2]
    steps = np.linalg.norm(np.diff(path, axis=1), axis=-1)
    progress = np.concatenate([np.zeros((len(path), 1)), np.cumsum(steps, axis=1)], axis=1)
    progress /= np.maximum(progress[:, -1:], 1e-9)
    start, end, top = path[:, 0], path[:, -1], object_starts[:, 1, :2]
    along = end - start
    closest = np.linalg.norm(path - top[:, None], axis=-1).argmin(1)  # where the drag passes the top block
    worlds = np.arange(len(path))
    u = progress[worlds, closest]
    # Sideways: across the drag's overall direction, on the side of the top block it already passes.
    normal = np.stack([-along[:, 1], along[:, 0]], -1) / np.maximum(np.linalg.norm(along, axis=-1, keepdims=True), 1e-9)
    across = ((path[worlds, closest] - top) * normal).sum(-1)
    direction = np.where(across[:, None] < 0, -normal, normal)
    shift = np.maximum(clearance - np.abs(across), 0.0)
    # Fully aside while within ``clearance`` of the block along the drag, easing back over DETOUR_WIDTH.
    length = np.maximum(np.linalg.norm(along, axis=-1, keepdims=True), 1e-9)
    beyond = np.maximum(np.abs(progress - u[:, None]) - clearance / length, 0.0)
    bump = 0.5 * (1 + np.cos(np.pi * np.minimum(1.0, beyond / DETOUR_WIDTH)))
    bump *= np.minimum(1.0, np.minimum(progress, 1.0 - progress) / DETOUR_ENDS)  # the drag's ends stay put
    bent = position.copy()
    bent[:, carry, :2] += (shift[:, None] * bump)[..., None] * direction[:, None]
    return bent


def keep_contact(demo: Demonstration, frames: np.ndarray, block: np.ndarray, rescaled: np.ndarray,
                 mapped: np.ndarray, object_starts: np.ndarray, goals: np.ndarray, radius: float) -> np.ndarray:
    """``mapped [N, S, 3]`` with the path near each block's start and goal moved, not rescaled.

    The rescale (eq. 1-3) multiplies the hand's offset from the block by ``a``: an approach that
    came down 2 cm beside the block's centre comes down up to 6 cm beside it at ``|a| = 3``, onto
    the block's edge, and pushes it away. Where the recorded hand is within ``radius`` (across the
    table) of its block's recorded start (or goal), its path is the recorded one shifted by the
    block's move (start to new start, goal to new goal), so the hand meets the block as the person's
    did; the weight falls linearly to the rescaled path at ``radius``. The start and goal
    themselves map as before. ``radius`` 0: unchanged (the paper's)."""
    if radius <= 0:
        return mapped
    recorded = demo.waypoints[frames, :3]  # [S, 3]
    result = mapped.copy()
    for anchors, targets in ((demo.object_starts, object_starts), (demo.goals, goals)):
        near = np.linalg.norm(recorded[:, :2] - anchors[block, :2], axis=-1)  # [S]
        weight = np.clip(1.0 - near / radius, 0.0, 1.0)[None, :, None]
        shifted = recorded + (targets[:, block] - anchors[block])  # [N, S, 3]
        result += np.where(rescaled, weight * (shifted - mapped), 0.0)
    return result


def first_step_of_each_block(demo: Demonstration, n_steps: int, path_share: float = 1.0) -> np.ndarray:
    """Per block, the first of ``n_steps`` steps at which the demonstration's path (played over
    ``path_share`` of them) serves it (stack: the top block from "switch" on; 0 for a block served
    from the start)."""
    block_of_step, _ = _segment_plan(demo, _frames_for_steps(demo.n_frames, n_steps, path_share))
    return np.array([np.flatnonzero(block_of_step == k)[0] if (block_of_step == k).any() else 0
                     for k in range(len(demo.object_starts))])


def rescale(
    demo: Demonstration,
    object_starts: np.ndarray,
    goals: np.ndarray,
    n_steps: int,
    *,
    max_scale: float = MAX_SCALE,
    gripper_delay: int = GRIPPER_DELAY_STEPS,
    clearance: float = 0.0,
    contact_radius: float = 0.0,
    path_share: float = 1.0,
) -> np.ndarray:
    """Per-step targets ``[N, n_steps, 4]`` (ee x, y, z, gripper width) for N new episodes.

    ``object_starts``, ``goals``: ``[N, n_obj, 3]``. The position targets are
    the rescaled waypoints (eq. 1-3, one map per segment); the width target of
    step t is the recorded width of step ``t - gripper_delay`` (never rescaled).
    ``clearance`` > 0 bends stack's drag around the top block (``detour``; 0, the paper's: straight);
    ``contact_radius`` > 0 keeps the hand's path near a block as recorded (``keep_contact``);
    ``path_share`` < 1 plays the recording over that share of the steps and holds its end after.
    A push from behind (demos/behind.py) maps the pushed block's path, the hand behind it.
    """
    a, b = axis_maps(demo, object_starts, goals, max_scale)
    frames = _frames_for_steps(demo.n_frames, n_steps, path_share)
    block, rescaled = _segment_plan(demo, frames)
    recorded = demo.waypoints[frames, :3]  # [S, 3]
    if pushes_from_behind(demo):
        # The pushed block's path is what maps onto the new start and goal; the hand stays behind it,
        # the recorded offset turned with the push (demos/behind.py). Nothing is near the block but the
        # hand's offset, so the contact radius has nothing to keep.
        offsets = pushed_offsets(demo)[frames]  # [S, 2]
        pushed = recorded.copy()
        pushed[:, :2] += offsets
        mapped = a[:, block] * pushed + b[:, block]
        recorded_span = demo.goals[0, :2] - demo.object_starts[0, :2]
        mapped[..., :2] -= turned(offsets, recorded_span, goals[:, 0, :2] - object_starts[:, 0, :2])
    else:
        mapped = a[:, block] * recorded + b[:, block]  # [N, S, 3]
        mapped = keep_contact(demo, frames, block, rescaled, mapped, object_starts, goals, contact_radius)
    position = detour(demo, frames, np.where(rescaled, mapped, recorded), object_starts, clearance)
    width_frames = frames[np.maximum(np.arange(n_steps) - gripper_delay, 0)]
    width = np.broadcast_to(demo.waypoints[width_frames, 3], (len(a), n_steps))
    return np.concatenate([position, width[..., None]], axis=-1)


# -- eq. 4: tracking ------------------------------------------------------------------
class DemoFollower:
    """Drives N worlds along demonstration-like paths: rescaled targets, OU noise, P tracking.

    ``reset`` when worlds start new episodes; ``act`` every step, passing each
    world's step index (``sim.elapsed_steps``). Pre-play uses it for the
    first steps of an episode; the augmentation for whole episodes.

    ``retarget``: when the path turns to a later block (stack's top block, at "switch"), the rest of
    the path is rescaled from where that block lies then, not where it started: it drops 4 cm as
    the episode starts and may land beside where it was drawn, and the bottom block's carry may
    nudge it (docs/DEMOS.md, "Tracking").

    ``steer_push``: a push from behind is closed on where the hand and the block are at each step
    (``behind.steered``), not only on the hand; ``steer_drag`` the same for a drag (``drag.steered_drag``).
    """

    def __init__(
        self,
        demo: Demonstration,
        num_worlds: int,
        n_steps: int,
        noise: NoiseRanges,
        rng: Rngs,
        tracking: Tracking = PAPER_TRACKING,
    ):
        self.demo = demo
        self.tracking = tracking
        self.n_steps = n_steps
        self.gains = tracking.gains
        self.noise = OUNoise(num_worlds, ACTION_DIM, noise, rng)
        self.targets = np.zeros((num_worlds, n_steps, ACTION_DIM))
        self.waited = np.zeros(num_worlds, dtype=np.int64)  # steps each world's path was held back this episode
        n_objects = len(demo.object_starts)
        self.object_starts = np.zeros((num_worlds, n_objects, 3))
        self.goals = np.zeros((num_worlds, n_objects, 3))
        # (step, block) pairs at which the path turns to a block that was not served from the start
        turns = first_step_of_each_block(demo, n_steps, tracking.path_share)
        self._turns = [(int(step), k) for k, step in enumerate(turns) if step > 0]
        steer = tracking.steer_push and pushes_from_behind(demo)
        frames = _frames_for_steps(demo.n_frames, n_steps, tracking.path_share)
        self._push = push_schedule(demo, frames) if steer else None
        self._dragging = drag_steps(demo, frames) if tracking.steer_drag and drags(demo) else None
        # The first step the path comes down below a block's top and a finger's clearance.
        low = np.flatnonzero(demo.waypoints[frames, 2] < OVER_BLOCK)
        self._descent = int(low[0]) if tracking.land_from_above and len(low) and not steer else None
        self.landed = np.zeros(num_worlds, dtype=bool)

    def reset(self, mask: np.ndarray | None, object_starts: np.ndarray, goals: np.ndarray) -> None:
        """New episodes in the worlds of ``mask`` (all if None); ``object_starts``, ``goals`` ``[N, n_obj, 3]`` of ALL worlds."""
        worlds = slice(None) if mask is None else np.flatnonzero(mask)
        self.object_starts[worlds] = object_starts[worlds]
        self.goals[worlds] = goals[worlds]
        self.targets[worlds] = self._path(worlds)
        self.waited[worlds] = 0
        self.landed[worlds] = False
        self.noise.reset(mask)

    def _path(self, worlds) -> np.ndarray:
        tracking = self.tracking
        return rescale(
            self.demo, self.object_starts[worlds], self.goals[worlds], self.n_steps,
            gripper_delay=tracking.gripper_delay, clearance=tracking.clearance, contact_radius=tracking.contact_radius,
            path_share=tracking.path_share,
        )

    def _retarget(self, observation: np.ndarray, step: np.ndarray) -> None:
        """The rest of the path of the worlds turning to a later block now, rescaled from where it lies."""
        for turn, k in self._turns:
            worlds = np.flatnonzero(step == turn)
            if len(worlds):
                self.object_starts[worlds, k] = observation[worlds, block_position(k)]
                self.targets[worlds, turn:] = self._path(worlds)[:, turn:]

    def act(self, observation: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """Clipped actions ``[N, 4]`` for each world at its step ``steps [N]``."""
        step = np.clip(np.asarray(steps) - self.waited, 0, self.n_steps - 1)
        if self.tracking.arrive_tolerance > 0:
            step = self._wait_for_arrival(observation, step)
        if self._descent is not None:
            step, high = self._hold_until_over(observation, step)
        if self.tracking.retarget:
            self._retarget(observation, step)
        targets = self.targets[np.arange(len(step)), step]
        if self._descent is not None:
            targets[high, 2] = np.maximum(targets[high, 2], OVER_BLOCK)
        if self._push is not None:
            block = observation[:, block_position(0)][:, :2]
            targets = steered(targets, step, ee_position(observation), block, self.object_starts[:, 0, :2],
                              self.goals[:, 0, :2], self._push, self.tracking.position_gain)
        if self._dragging is not None:
            targets = steered_drag(targets, self._dragging[step], ee_position(observation),
                                   observation[:, block_position(0)], self.goals[:, 0, :2], self.tracking.position_gain,
                                   self.tracking.drag_height)
        actions = track(targets, observation, self.noise.sample(), self.gains)
        if self.tracking.open_at_once:
            actions[targets[:, 3] > gripper_width(observation) + OPENING, 3] = 1.0
        limit = self.tracking.max_action
        actions[:, :3] = np.clip(actions[:, :3], -limit, limit)
        return actions

    def _hold_until_over(self, observation: np.ndarray, step: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """From the path's descent on, until the hand is within ``behind.ARRIVED`` (across the table) of
        its target, the path is held one step back and the hand kept ``behind.OVER_BLOCK`` high (at most
        MAX_WAIT steps an episode, then it comes down where it is): it lands from above, not beside
        the block. The step of each world, and which are held high."""
        worlds = np.arange(len(step))
        coming_down = (step >= self._descent) & ~self.landed
        over = np.linalg.norm(ee_position(observation)[:, :2] - self.targets[worlds, step, :2], axis=-1) <= ARRIVED
        high = coming_down & ~over & (self.waited < MAX_WAIT)
        self.landed |= coming_down & ~high
        self.waited += high
        return np.where(high, np.maximum(step - 1, 0), step), high

    def _wait_for_arrival(self, observation: np.ndarray, step: np.ndarray) -> np.ndarray:
        """Hold the path one step back where the fingers would start to close before the hand has
        arrived within ``tracking.arrive_tolerance`` of where they close (at most MAX_WAIT steps an episode)."""
        worlds = np.arange(len(step))
        previous = np.maximum(step - 1, 0)
        closing = (self.targets[worlds, step, 3] < CLOSED_WIDTH) & (self.targets[worlds, previous, 3] >= CLOSED_WIDTH)
        away = np.linalg.norm(ee_position(observation) - self.targets[worlds, step, :3], axis=-1) > self.tracking.arrive_tolerance
        wait = closing & away & (step > 0) & (self.waited < MAX_WAIT)
        self.waited += wait
        return np.where(wait, previous, step)


# -- generation in the batched env --------------------------------------------------------
class DemoAugmenter:
    """Generates successful episodes of ``sim``'s task from ``demo``; counts attempts and successes.

    All worlds start together with starts and goals drawn by the task, run
    the whole fixed-length episode, and the worlds that end in success are
    kept (a world the physics had to reset mid-episode is a failed attempt).

    ``retries``: a world whose attempt failed starts its next one from the same draw of starts and
    goals (a new noise draw), up to this many times, before the task draws again (0: the paper's,
    every attempt a new draw). Keeping only successes keeps the easy draws: stack's top block beside
    the bottom one is kept half as often as elsewhere; tried again, the hard draws reach the buffer
    in about the share the task draws them (``draws_solved / draws``: the share of draws kept).
    """

    def __init__(
        self,
        sim: TaskSimulation,
        demo: Demonstration,
        noise: NoiseRanges = AUTHORS_NOISE,
        seed: int | None = None,
        tracking: Tracking = PAPER_TRACKING,
        retries: int = 0,
    ):
        if demo.task != sim.task.name:
            raise ValueError(f"a {demo.task!r} demonstration cannot drive the {sim.task.name!r} task")
        if isinstance(retries, bool) or not isinstance(retries, int | np.integer) or retries < 0:
            raise ValueError(f"retries must be a whole number >= 0, got {retries!r}")
        self.sim = sim
        self.demo = demo
        self.noise = noise
        self.n_steps = sim.task.max_episode_steps
        self.follower = DemoFollower(demo, sim.num_worlds, self.n_steps, noise, np.random.default_rng(seed), tracking)
        self.attempts = 0
        self.successes = 0
        self.retries = int(retries)
        self.draws = 0  # distinct draws of starts and goals attempted
        self._drawn: list[tuple[np.ndarray, np.ndarray] | None] = [None] * sim.num_worlds  # each world's draw
        self._tries = np.zeros(sim.num_worlds, dtype=np.int64)  # attempts made at each world's current draw
        self._again = np.zeros(sim.num_worlds, dtype=bool)  # the world's next attempt repeats its draw
        self.failures = FailureReport()
        self.batch_reasons = np.zeros(0, dtype=object)
        self._first_step_of_block = first_step_of_each_block(demo, self.n_steps, tracking.path_share)

    def run_batch(self) -> tuple[TensorDict, np.ndarray]:
        """One episode in every world: ``(episodes [N, T], success [N])``."""
        sim, n, steps = self.sim, self.sim.num_worlds, self.n_steps
        obs = self._reset_all()
        self.follower.reset(None, sim.object_positions(), sim.goals)
        observations = [obs]
        actions = np.zeros((steps, n, ACTION_DIM), dtype=np.float32)
        rewards = np.zeros((steps, n), dtype=np.float32)
        unstable = np.zeros(n, dtype=bool)
        for t in range(steps):
            # Step with the stored (float32) action itself, so that the buffer holds exactly what was executed.
            actions[t] = self.follower.act(obs.observation, sim.elapsed_steps)
            result = sim.step(actions[t])
            obs = result.obs
            observations.append(obs)
            rewards[t] = result.reward
            unstable |= result.unstable
        success = obs.is_success & ~unstable
        self.attempts += n
        self.successes += int(success.sum())
        self._tries += 1
        self._again = ~success & (self._tries <= self.retries)
        trajectory = np.stack([o.observation for o in observations], 1)  # [N, T+1, obs]
        tilts = np.stack([block_tilt(trajectory, k) for k in range(len(self.demo.object_starts))], -1)
        reasons, missed_by = failure_reasons(
            np.stack([o.achieved_goal for o in observations], 1).reshape(n, steps + 1, -1, 3),
            sim.goals, success, unstable, sim.task.distance_threshold, self._first_step_of_block, tilts)
        self.failures.add(reasons, missed_by)
        self.batch_reasons = np.full(n, "", dtype=object)  # the last batch's reason per world ("": a success)
        self.batch_reasons[~success] = reasons
        return stack_episodes(observations, actions, rewards), success

    @property
    def draws_solved(self) -> int:
        """Draws of starts and goals that ended in a success: one success per draw at most (after a
        success the world draws anew), so as many as the successes."""
        return self.successes

    @property
    def success_share(self) -> float:
        """``successes / attempts`` over every batch run so far.

        Raises ZeroDivisionError (with a message saying so) before any attempt: a share of nothing
        is not a number, and a silent nan would print as one in a table.
        """
        if self.attempts == 0:
            raise ZeroDivisionError("no augmentation attempt made yet: the success share is undefined")
        return self.successes / self.attempts

    def attempt(
        self, n: int, each_batch: Callable[[TensorDict, np.ndarray], None] | None = None
    ) -> float:
        """Run whole batches until at least ``n`` attempts have been made; returns ``success_share``.

        ``n`` counts every attempt of this augmenter, those made before the call included, so on a new
        augmenter this runs ``ceil(n / num_worlds)`` batches (none if ``n`` attempts are already made).
        ``each_batch(episodes, success)`` is called with what each batch's ``run_batch`` returns
        (``batch_reasons`` then holds that batch's reasons). The draws are exactly those of
        ``while self.attempts < n: self.run_batch()``.
        """
        if n < 1:
            raise ValueError(f"n must be >= 1, got {n}")
        while self.attempts < n:
            episodes, success = self.run_batch()
            if each_batch is not None:
                each_batch(episodes, success)
        return self.success_share

    def _reset_all(self) -> Observation:
        """Start every world with the task's draw of starts and goals, rounded to float32, or with its
        last draw again where that failed and has retries left.

        The rounding makes the stored (float32) first observation an exact
        record of the initial state: a stored episode replays bit for bit.
        """
        sim = self.sim
        for i in range(sim.num_worlds):
            if not self._again[i]:
                starts, goals = sim.task.draw_episode(sim.rngs[i])
                self._drawn[i] = (starts.astype(np.float32).astype(np.float64), goals.astype(np.float32).astype(np.float64))
                self._tries[i] = 0
                self.draws += 1
            starts, goals = self._drawn[i]
            sim.reset_world(i, starts.copy(), goals.copy())
        return sim.observe()

    def collect(
        self,
        n_success: int,
        max_attempts: int | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> TensorDict:
        """Run batches until ``n_success`` successful episodes (or ``max_attempts``); returns at most ``n_success``.

        At least one batch runs. ``progress(k)`` is called with the number of new successes after each batch.
        """
        if n_success < 1:
            raise ValueError(f"n_success must be >= 1, got {n_success}")
        kept: list[TensorDict] = []
        found = 0
        start_attempts = self.attempts
        while not kept or (
            found < n_success and (max_attempts is None or self.attempts - start_attempts < max_attempts)
        ):
            episodes, success = self.run_batch()
            new = episodes[torch.from_numpy(np.flatnonzero(success)[: n_success - found])]
            kept.append(new)
            found += new.batch_size[0]
            if progress is not None:
                progress(new.batch_size[0])
        episodes = torch.cat(kept)
        episodes["episode"] = torch.arange(episodes.batch_size[0])[:, None].expand(episodes.batch_size).clone()
        return episodes

    def metadata(self) -> dict:
        """What a buffer made by this augmenter records about its origin."""
        return {
            "task": self.sim.task.name,
            "gripper_action_scale": self.sim.robot.gripper_action_scale,
            "redraw_solved_starts": self.sim.task.redraw_solved_starts,
            "clock": self.sim.clock,
            "demo_source": self.demo.source,
            "noise": self.noise.as_dict(),
            "tracking": self.follower.tracking.as_dict(),
            "randomization": self.sim.randomization.active_factors(),
            "max_scale": MAX_SCALE,
            "attempts": self.attempts,
            "successes": self.successes,
            "retries": self.retries,
            "draws": self.draws,
            "draws_solved": self.draws_solved,
            "failures": self.failures.as_dict(),
        }


@contextmanager
def augmenter_for(
    demo: Demonstration,
    *,
    num_worlds: int = 64,
    seed: int | None = 0,
    gripper_action_scale: float = 1.0,
    noise: NoiseRanges = AUTHORS_NOISE,
    tracking: Tracking = PAPER_TRACKING,
    redraw_solved_starts: bool = False,
    num_threads: int | None = None,
    retries: int = 0,
) -> Iterator[DemoAugmenter]:
    """A DemoAugmenter of ``demo`` in its own simulation of ``demo.task``, closed on leaving the block.

    The simulation (``num_worlds``, ``seed``, ``gripper_action_scale``, ``num_threads``, the task with
    ``redraw_solved_starts``) and the augmenter (``noise``, ``tracking``, ``retries``, the same ``seed``) are built
    as ``TaskSimulation(make_task(...), ...)`` then ``DemoAugmenter(sim, demo, ...)`` would be. The
    augmenter's counts stay readable after the block::

        with augmenter_for(demo, gripper_action_scale=0.3, noise=NoiseRanges(process="authors")) as augmenter:
            share = augmenter.attempt(256)
    """
    sim = TaskSimulation(make_task(demo.task, redraw_solved_starts=redraw_solved_starts), num_worlds, seed,
                         num_threads, gripper_action_scale)
    try:
        yield DemoAugmenter(sim, demo, noise, seed=seed, tracking=tracking, retries=retries)
    finally:
        sim.close()


def stack_episodes(observations: list[Observation], actions: np.ndarray, rewards: np.ndarray) -> TensorDict:
    """Stack T+1 batched observations and T steps into episodes ``[N, T]`` (TorchRL collector layout)."""

    def stacked(field: str) -> torch.Tensor:  # [N, T+1, ...]
        return torch.from_numpy(np.stack([getattr(o, field) for o in observations], axis=1))

    n, steps = actions.shape[1], actions.shape[0]
    obs, achieved, desired = stacked("observation"), stacked("achieved_goal"), stacked("desired_goal")
    success = stacked("is_success")[:, 1:, None]
    last = torch.zeros(n, steps, 1, dtype=torch.bool)
    last[:, -1] = True  # episodes have a fixed length and end by truncation only
    return TensorDict(
        {
            "observation": obs[:, :-1],
            "achieved_goal": achieved[:, :-1],
            "desired_goal": desired[:, :-1],
            "action": torch.from_numpy(actions).transpose(0, 1),
            "episode": torch.zeros(n, steps, dtype=torch.int64),
            "next": {
                "observation": obs[:, 1:],
                "achieved_goal": achieved[:, 1:],
                "desired_goal": desired[:, 1:],
                "reward": torch.from_numpy(rewards).transpose(0, 1)[..., None],
                "is_success": success,
                "done": last.clone(),
                "terminated": torch.zeros_like(last),
                "truncated": last,
            },
        },
        batch_size=[n, steps],
    )


def generate(
    sim: TaskSimulation,
    demo: Demonstration,
    n_success: int,
    sigma_range: tuple[float, float] = (0.0, 0.3),
    theta_range: tuple[float, float] = (0.1, 0.5),
    *,
    ou_dt: float | None = None,
    seed: int | None = None,
    max_attempts: int | None = None,
) -> TensorDict:
    """Exactly ``n_success`` successful episodes ``[E, T]`` generated from ``demo`` in ``sim``.

    Raises RuntimeError if ``max_attempts`` episodes did not yield that many.
    """
    ranges = NoiseRanges(sigma_range, theta_range) if ou_dt is None else NoiseRanges(sigma_range, theta_range, ou_dt)
    augmenter = DemoAugmenter(sim, demo, ranges, seed)
    episodes = augmenter.collect(n_success, max_attempts)
    if episodes.batch_size[0] < n_success:
        raise RuntimeError(
            f"only {episodes.batch_size[0]} of {n_success} successful episodes after {augmenter.attempts} attempts"
        )
    return episodes
