"""The preview of an augmented demo buffer: the recorded path beside a sample of generated ones (a
figure), and a few generated episodes replayed from their stored actions (a video)."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import matplotlib

matplotlib.use("Agg")  # figures are written to files, never shown
import matplotlib.pyplot as plt
import numpy as np
from tensordict import TensorDict

from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.envs.layout import ee_position
from torchrl_demoaug.tasks import make_task


def plot_paths(demo: Demonstration, episodes: TensorDict, n_paths: int, path: Path) -> None:
    """The recorded path (left) beside ``n_paths`` generated end-effector paths (right), sim frame."""
    fig = plt.figure(figsize=(12, 5.5))
    recorded = fig.add_subplot(1, 2, 1, projection="3d")
    closed = demo.waypoints[:, 3] < 0.04
    xyz = demo.waypoints[:, :3]
    recorded.plot(*xyz.T, color="0.4", lw=1)
    recorded.scatter(*xyz[closed].T, s=4, color="tab:red", label="gripper closed")
    recorded.scatter(*demo.object_starts.T, marker="s", s=60, color="tab:blue", label="block starts")
    recorded.scatter(*demo.goals.T, marker="*", s=120, color="tab:green", label="goals")
    recorded.set_title(f"recorded: {demo.source.get('file', demo.source.get('kind', ''))}")
    recorded.legend(loc="upper left", fontsize=8)

    generated = fig.add_subplot(1, 2, 2, projection="3d")
    n_obj = len(demo.object_starts)
    for k in range(min(n_paths, episodes.batch_size[0])):
        observations = np.concatenate(
            [episodes["observation"][k].numpy(), episodes["next", "observation"][k, -1:].numpy()]
        )
        ee = ee_position(observations)
        (line,) = generated.plot(*ee.T, lw=0.8)
        starts = episodes["achieved_goal"][k, 0].numpy().reshape(n_obj, 3)
        goals = episodes["desired_goal"][k, 0].numpy().reshape(n_obj, 3)
        generated.scatter(*starts.T, marker="s", s=20, color=line.get_color())
        generated.scatter(*goals.T, marker="*", s=50, color=line.get_color())
    generated.set_title(f"{min(n_paths, episodes.batch_size[0])} generated episodes (squares: starts, stars: goals)")
    for ax in (recorded, generated):
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_xlim(-0.2, 0.2)
        ax.set_ylim(-0.2, 0.2)
        ax.set_zlim(0.0, 0.25)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_video(episodes: TensorDict, path: Path, task: str, gripper_action_scale: float, n_episodes: int, view) -> None:
    """Replay the first ``n_episodes`` stored episodes from their stored starts, goals and actions, and film them
    (``view``: the camera, width, height and fps, as conf/augment_demo.yaml's ``preview``)."""
    sim = TaskSimulation(make_task(task), num_worlds=1, seed=0, gripper_action_scale=gripper_action_scale)
    n_obj = len(sim.task.objects)
    try:
        with imageio.get_writer(path, fps=view.fps, macro_block_size=8) as video:
            for k in range(min(n_episodes, episodes.batch_size[0])):
                starts = episodes["achieved_goal"][k, 0].double().numpy().reshape(n_obj, 3)
                goals = episodes["desired_goal"][k, 0].double().numpy().reshape(n_obj, 3)
                sim.reset_world(0, starts, goals)
                video.append_data(sim.render(0, view.camera, view.width, view.height))
                for action in episodes["action"][k].numpy():
                    sim.step(action[None])
                    video.append_data(sim.render(0, view.camera, view.width, view.height))
    finally:
        sim.close()
