"""What a training epoch sends to wandb, through torchrl's WandbLogger as train.py builds it."""

import imageio.v2 as imageio
import numpy as np
from omegaconf import OmegaConf

from torchrl_demoaug.learner.metrics import log_epoch_to_wandb, make_wandb_logger


def test_each_epoch_is_one_wandb_row_at_the_epoch_with_its_video(tmp_path, monkeypatch):
    monkeypatch.setenv("WANDB_MODE", "offline")
    cfg = OmegaConf.create({"wandb": True, "mode": "offline", "exp_name": "push_quick_seed0", "project": "test"})
    logger = make_wandb_logger(cfg, tmp_path, run_id=None)
    sent = []
    logger.experiment.log = lambda payload, **kwargs: sent.append((payload, kwargs))  # what reaches wandb
    video = tmp_path / "epoch_0001.mp4"
    imageio.mimwrite(video, np.zeros((4, 16, 16, 3), dtype=np.uint8), fps=4)
    rows = [{"epoch": k, "eval_success": 0.5 + k / 10, "loss_critic": 0.1, "env_steps": 8000 * (k + 1)} for k in range(3)]
    for row in rows:
        log_epoch_to_wandb(logger, row, row["epoch"], video if row["epoch"] == 1 else None)
    logger.experiment.finish()
    assert len(sent) == 3  # one row per epoch, not one per scalar
    for (payload, kwargs), row in zip(sent, rows, strict=True):
        assert payload["step"] == row["epoch"] and "step" not in kwargs  # the x axis is the epoch
        assert {k: payload[k] for k in row} == row
        assert ("policy_video" in payload) == (row["epoch"] == 1)
    assert type(sent[1][0]["policy_video"]).__name__ == "Video"
