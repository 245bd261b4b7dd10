"""Per-epoch metrics: a CSV file always, wandb (through torchrl's logger) when enabled,
and the rule that ends a run early on them.

On resume the CSV is cut back to the checkpoint's epoch before anything is
appended, so an epoch logged but not checkpointed before a crash is neither
lost nor duplicated.
"""

from __future__ import annotations

import csv
from pathlib import Path


class MetricsCSV:
    def __init__(self, path: Path, resume_after_epoch: int | None = None):
        self.path = Path(path)
        self.rows: list[dict] = []
        if resume_after_epoch is not None and self.path.exists():
            with self.path.open() as f:
                self.rows = [r for r in csv.DictReader(f) if int(r["epoch"]) <= resume_after_epoch]
            self._rewrite()
        elif self.path.exists():
            self.path.unlink()

    def log(self, row: dict) -> None:
        self.rows.append({k: row[k] for k in row})
        self._rewrite()

    def _rewrite(self) -> None:
        fields: list[str] = []
        for row in self.rows:
            fields += [k for k in row if k not in fields]
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=fields)
            writer.writeheader()
            writer.writerows(self.rows)
        tmp.replace(self.path)


def make_wandb_logger(cfg, run_dir: Path, run_id: str | None):
    """torchrl's WandbLogger, offline unless ``cfg.mode`` says otherwise; None when disabled."""
    if not cfg.wandb:
        return None
    from torchrl.record.loggers import WandbLogger

    return WandbLogger(
        exp_name=cfg.exp_name,
        offline=cfg.mode == "offline",
        save_dir=str(run_dir),
        project=cfg.project,
        id=run_id,
        resume="allow",
    )


def log_epoch_to_wandb(wandb_logger, row: dict, epoch: int, video: Path | None = None) -> None:
    """The epoch's scalars and video as one wandb row whose step is the epoch: logged apart,
    each call would advance wandb's step, and a video logged at an older step is dropped."""
    payload = dict(row)
    if video is not None:
        import wandb

        payload["policy_video"] = wandb.Video(str(video))
    wandb_logger.log_metrics(payload, step=epoch)


SHARE_TOLERANCE = 1e-6  # far below one episode in a thousand, far above float32's rounding of a share


def stop_rule_met(stop, rows: list[dict]) -> str | None:
    """Why the run should stop now (``stop`` in conf/train.yaml), or None to go on.

    ``rows``: the metrics so far (numbers, or their text when read back on resume).
    """
    if stop.max_env_steps is not None and rows and float(rows[-1]["env_steps"]) >= stop.max_env_steps:
        return f"env-step budget {stop.max_env_steps} reached"
    recent = [float(row["eval_success"]) for row in rows[-stop.consecutive :]]
    # Runs made before evaluate() counted its successes logged float32 means (36 of 40 as
    # 0.89999998): a share within SHARE_TOLERANCE of the bar is at it (plot.py reads them alike).
    if stop.success is not None and len(recent) == stop.consecutive and min(recent) >= stop.success - SHARE_TOLERANCE:
        return f"eval success >= {stop.success} on {stop.consecutive} evaluations in a row"
    return None



def run_summary(task: str, stop, rows: list[dict], setup_s: float | None = None) -> str:
    """The one line a run ends with: solved (its success stop rule met on its last evaluations) or
    not, after how many env steps and minutes; ``setup_s``: the seconds spent before the first
    epoch (the demo buffer's augmentation), told beside the training's."""
    if not rows:
        return f"{task}: no epoch trained"
    last, best = rows[-1], max(float(row["eval_success"]) for row in rows)
    minutes = float(last["wall_clock_s"]) / 60
    cost = f"{int(float(last['env_steps'])):,} env steps and {minutes:.1f} min of training"
    if setup_s:
        cost += f" (+{setup_s / 60:.1f} min making the demo buffer)"
    recent = [float(row["eval_success"]) for row in rows[-stop.consecutive:]]
    if stop.success is not None and len(recent) == stop.consecutive and min(recent) >= stop.success - SHARE_TOLERANCE:
        return (f"{task} SOLVED: evaluation success {', '.join(f'{s:.2f}' for s in recent)} in the last "
                f"{stop.consecutive} epochs (bar {stop.success:g}), after {cost}")
    return f"{task} not solved: final evaluation success {float(last['eval_success']):.2f} (best {best:.2f}), after {cost}"
