"""Augment one demonstration into a buffer of successful episodes (the paper's eq. 1-4).

    python scripts/augment_demo.py task=pick_and_place n_episodes=2000
    python scripts/augment_demo.py task=push demo.name=push_drag noise.sigma=[0,0.1]
    python scripts/augment_demo.py task=stack demo.name=path/to/my_demo.jsonl
    python scripts/augment_demo.py task=pick_and_place demo.policy_run=~/runs/pick_and_place/pick_and_place_human/seed0

Writes ``<out_dir>/buffer`` (memory-mapped TensorDict + demo_buffer.json),
``<out_dir>/preview_paths.png`` (the recorded path beside a sample of
generated ones) and ``<out_dir>/preview.mp4`` (a few generated episodes
replayed from their stored actions). Settings: conf/augment_demo.yaml.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering for the video; must precede the mujoco import

import time
from pathlib import Path

import hydra
from omegaconf import DictConfig
from tqdm import tqdm

from torchrl_demoaug.demos.augment import DemoAugmenter, save_demo_buffer
from torchrl_demoaug.demos.format import Demonstration, load
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.oculus import import_oculus, load_shipped
from torchrl_demoaug.demos.preview import plot_paths, write_video
from torchrl_demoaug.demos.recordings import DEFAULT_DEMO_FOR_TASK, SHIPPED_DEMOS
from torchrl_demoaug.demos.tracking import Tracking
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.learner.demo_sources import agent_demonstration
from torchrl_demoaug.tasks import make_task

CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")


def load_demo(cfg: DictConfig) -> Demonstration:
    if cfg.demo.policy_run is not None:
        return agent_demonstration(cfg.task, cfg.demo.policy_run, cfg.gripper_action_scale)
    name = cfg.demo.name if cfg.demo.name is not None else DEFAULT_DEMO_FOR_TASK[cfg.task]
    if name in SHIPPED_DEMOS:
        demo = load_shipped(name)
        if demo.task != cfg.task:
            raise ValueError(f"shipped demo {name!r} is a {demo.task!r} demonstration, not {cfg.task!r}")
        return demo
    path = Path(name)
    if path.suffix == ".txt":
        return import_oculus(path, cfg.task, cfg.demo.style)
    return load(path, task=cfg.task)


@hydra.main(config_path=CONF_DIR, config_name="augment_demo", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> None:
    demo = load_demo(cfg)
    noise = NoiseRanges.from_config(cfg.noise)
    task = make_task(cfg.task, redraw_solved_starts=cfg.redraw_solved_starts)
    sim = TaskSimulation(task, cfg.num_worlds, cfg.seed, cfg.num_threads, cfg.gripper_action_scale, clock=cfg.clock)
    augmenter = DemoAugmenter(sim, demo, noise, seed=cfg.seed, tracking=Tracking.from_config(cfg.tracking), retries=cfg.retries)
    print(f"demo: {demo.source.get('file', demo.source.get('kind'))} ({demo.n_frames} waypoints), task {cfg.task}")

    start = time.perf_counter()
    with tqdm(total=cfg.n_episodes, unit="episode", desc="successful episodes") as bar:

        def progress(new: int) -> None:
            bar.update(new)
            bar.set_postfix(success_share=f"{augmenter.success_share:.3f}")

        episodes = augmenter.collect(cfg.n_episodes, cfg.max_attempts, progress)
    elapsed = time.perf_counter() - start
    sim.close()

    print(f"succeeded: {augmenter.successes} of {augmenter.attempts} attempts (share {augmenter.success_share:.3f}); "
          f"{augmenter.draws_solved} of {augmenter.draws} draws of starts and goals, {augmenter.retries} retries each")
    print(f"failed: {augmenter.failures.summary() or 'none'}")
    print(
        f"speed: {episodes.batch_size[0] / elapsed:.1f} successful episodes/s, "
        f"{augmenter.attempts / elapsed:.1f} attempts/s, {augmenter.attempts * augmenter.n_steps / elapsed:.0f} env steps/s"
    )
    if episodes.batch_size[0] < cfg.n_episodes:
        print(f"warning: max_attempts reached with {episodes.batch_size[0]} of {cfg.n_episodes} episodes")

    out_dir = Path(cfg.out_dir)
    buffer = save_demo_buffer(episodes, out_dir / "buffer", augmenter.metadata())
    print(f"buffer: {buffer} ({episodes.batch_size[0]} episodes x {episodes.batch_size[1]} steps)")
    if cfg.preview.paths > 0:
        plot_paths(demo, episodes, cfg.preview.paths, out_dir / "preview_paths.png")
        print(f"preview: {out_dir / 'preview_paths.png'}")
    if cfg.preview.video_episodes > 0:
        write_video(episodes, out_dir / "preview.mp4", cfg.task, cfg.gripper_action_scale, cfg.preview.video_episodes,
                    cfg.preview)
        print(f"video: {out_dir / 'preview.mp4'}")


if __name__ == "__main__":
    main()
