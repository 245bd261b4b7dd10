"""Success rate of a trained policy over N episodes, and a video.

    python scripts/evaluate.py runs/push/<run> --episodes 100 --video runs/push/<run>/eval.mp4

Loads the run's last checkpoint (networks and normaliser) and its config,
runs the deterministic policy in fresh episodes (a seed apart from training's)
and prints the share that end in success.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from omegaconf import OmegaConf

from torchrl_demoaug.learner.checkpoint import load_run_policy
from torchrl_demoaug.learner.evaluation import evaluate, record_video
from torchrl_demoaug.learner.factories import make_panda_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=123)
    parser.add_argument("--video", type=Path, default=None, help="write an mp4 of one episode here")
    args = parser.parse_args()

    policy, cfg, epoch = load_run_policy(args.run_dir)
    cfg = OmegaConf.create(cfg)
    # The env as the run trained in it (its gripper action scale and start draws).
    env = make_panda_env(cfg, args.episodes, args.seed)
    success = evaluate(env, policy)
    print(f"{cfg.env.task}: success {success:.3f} over {args.episodes} episodes (checkpoint of epoch {epoch})")
    if args.video:
        print("video:", record_video(make_panda_env(cfg, 1, args.seed), policy, args.video))
    env.close()


if __name__ == "__main__":
    main()
