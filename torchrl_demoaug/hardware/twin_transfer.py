"""A trained policy on the MuJoCo twin of the hardware env, at the hardware's default settings, zero-shot.

What the Franka would run, with the robot and the world simulated (hardware/twins.py
``MujocoTwin``): the policy sees only what the wrist camera's rendered images give
the AprilTag tracker; its targets are held to the default 0.25 m/s speed cap
(``SafetyLimits.max_ee_speed``, about 1 cm a step where training moves 3-4 cm); a
hidden block the hand touches moves with it (the default follow radius); the goal
comes from the goal tag, on the table (the hardware's default ``goal.lift`` 0, so a
pick-and-place goal is on the table too); episodes last the task's steps. Each
episode is scored by the twin's physics (the true block positions against the
perceived goal) and, beside it, by what the perception saw.

One setting differs from the hardware's default on purpose: a block may stay unseen
for the whole episode (``max_frames_unseen`` = the episode length; the hardware
stops after 10 frames). The MJCF wrist camera cannot see a block under or between
the fingers, so with the hardware's stop every push and grasp ends early (docs/RESULTS.md,
"Sim to real"): that scores the camera's mount, not the policy. Pass
``max_frames_unseen=10`` to score with the hardware's stop.
"""

from __future__ import annotations

import tempfile
from collections import Counter
from contextlib import ExitStack
from dataclasses import dataclass

from torchrl_demoaug.hardware.env import HardwareEnvConfig
from torchrl_demoaug.hardware.goals import GoalTag
from torchrl_demoaug.hardware.recording import EpisodeRecorder
from torchrl_demoaug.hardware.rig import make_hardware_env, open_mujoco_twin, run_policy_episodes, survey_pose
from torchrl_demoaug.hardware.safety import SafetyLimits
from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.tasks import Task

GOAL_TAG_ID = 24  # conf/collect_hardware.yaml's goal.tag_id


@dataclass(frozen=True)
class TwinScore:
    physics: float  # success share by the true block positions
    perceived: float  # ... by what the perception saw
    episodes: int
    stop_reasons: dict[str, int]  # why the episodes ended ("time limit" for a full one), with counts


def twin_success(
    policy, task: Task, episodes: int, seed: int, gripper_action_scale: float, max_frames_unseen: int | None = None,
    capped_steps: str = "shortened", clock: bool = False,
) -> TwinScore:
    """The deterministic ``policy`` over ``episodes`` twin episodes (block starts and goals drawn from
    ``seed``, kept where the survey camera sees them); ``max_frames_unseen`` None: the episode length;
    ``capped_steps``, ``clock``: the hardware env's (``HardwareEnvConfig``)."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes}: score at least one episode")
    layout = TagLayout.default(len(task.objects), goal_tag_id=GOAL_TAG_ID)
    if max_frames_unseen is None:
        max_frames_unseen = task.max_episode_steps  # the unseen counts restart each episode: never reached
    config = HardwareEnvConfig(
        gripper_action_scale=gripper_action_scale,
        max_episodes=episodes,
        safety=SafetyLimits(max_frames_unseen=max_frames_unseen),
        capped_steps=capped_steps,
        clock=clock,
    )
    # The recordings (steps, camera frames) only feed the episode summaries here: a scratch folder.
    with tempfile.TemporaryDirectory(prefix="twin_episodes_") as recordings, ExitStack() as stack:
        rig = open_mujoco_twin(stack, task, survey_pose(task, survey_lift=config.survey_lift), goal_tag_id=GOAL_TAG_ID,
                               seed=seed)
        recorder = EpisodeRecorder(recordings, len(task.objects))
        env = make_hardware_env(task, rig, GoalTag(task, GOAL_TAG_ID, layout.half_size), layout, config, recorder)
        stack.callback(env.close)
        report = run_policy_episodes(env, policy)
    done = report["episodes"]
    if len(done) < episodes:  # a score over fewer episodes than asked would be filed as if it were complete
        raise RuntimeError(f"the twin parked after {len(done)} of {episodes} episodes: {report['stopped_because']}")
    return TwinScore(
        physics=sum(s["true_success"] for s in done) / episodes,
        perceived=sum(s["success"] for s in done) / episodes,
        episodes=episodes,
        stop_reasons=dict(Counter(s["stop_reason"] for s in done)),
    )
