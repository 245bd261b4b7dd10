"""Per-epoch metrics: a CSV file always, wandb (through torchrl's logger) when enabled,
the epoch's mean loss terms, the check a metrics file must pass to be filed as a record,
and the rule that ends a run early on them.

Every checkpoint keeps its own copy of the rows: on resume ``metrics.csv`` is
rewritten from it (``saved_metrics_rows``), so an epoch logged but not checkpointed before a crash is
neither lost nor duplicated, and a file deleted, cut mid-row or overwritten
since is repaired (and the repair logged).
"""

from __future__ import annotations

import csv
import io
import logging
import math
from pathlib import Path

import torch

log = logging.getLogger(__name__)
# What every row of every run holds (train.py writes them): the columns a record is read by.
REQUIRED_COLUMNS = ("epoch", "eval_success", "train_success", "env_steps", "episodes", "wall_clock_s")
FINITE_COLUMNS = ("epoch", "eval_success", "env_steps", "episodes", "wall_clock_s")  # train_success: nan where unknown (SB3)


class MetricsCSV:
    def __init__(self, path: Path, saved_rows: list[dict] | None = None):
        """``saved_rows``: a resume's rows, from its checkpoint; None: a new run (any old file is replaced)."""
        self.path = Path(path)
        self.rows: list[dict] = [dict(row) for row in saved_rows or []]
        if saved_rows is None:
            self.path.unlink(missing_ok=True)
            return
        before = self._read_text()
        self._rewrite()
        if before != self._read_text():
            log.warning("%s did not hold the checkpoint's %d epochs (%s): rewritten from the checkpoint's copy",
                        self.path, len(self.rows), "absent" if before is None else "it differed")

    def log(self, row: dict) -> None:
        self.rows.append({k: row[k] for k in row})
        self._rewrite()

    def _read_text(self) -> str | None:
        try:
            return self.path.read_bytes().decode("utf-8", errors="replace")
        except FileNotFoundError:
            return None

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


def read_metrics(path: Path, last_epoch: int | None = None) -> list[dict]:
    """The rows of a run's ``metrics.csv`` once they are what train.py writes: the required
    columns, a number (or empty) in every cell, one row per epoch from 0, and, given
    ``last_epoch`` (the provenance's), up to that epoch; else ``ValueError`` naming the file,
    the row and what is wrong."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
        reader = csv.DictReader(io.StringIO(text, newline=""))
        rows, header = list(reader), reader.fieldnames or []
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a metrics file (not UTF-8 text)") from None
    except csv.Error as error:
        raise ValueError(f"{path}: not a CSV file ({error})") from None
    missing = [column for column in REQUIRED_COLUMNS if column not in header]
    if missing:
        raise ValueError(f"{path}: lacks the column(s) {', '.join(missing)}")
    if not rows:
        raise ValueError(f"{path}: holds no epoch")
    for line, row in enumerate(rows, start=2):
        if None in row or any(value is None for value in row.values()):
            raise ValueError(f"{path}, line {line}: {len(row) - (None in row)} cells where the header has {len(rows[0])}")
        for key, value in row.items():
            if value == "":
                continue
            try:
                number = float(value)
            except ValueError:
                raise ValueError(f"{path}, line {line}: {key}={value!r} is not a number") from None
            if key in FINITE_COLUMNS and not math.isfinite(number):
                raise ValueError(f"{path}, line {line}: {key}={value}")
        if any(row[key] == "" for key in FINITE_COLUMNS):
            raise ValueError(f"{path}, line {line}: an empty {', '.join(k for k in FINITE_COLUMNS if row[k] == '')}")
    epochs = [float(row["epoch"]) for row in rows]
    if epochs != list(range(len(rows))):
        raise ValueError(f"{path}: the epochs are {_span(epochs)}, not one row per epoch from 0")
    if last_epoch is not None and len(rows) - 1 != last_epoch:
        raise ValueError(f"{path}: its last epoch is {len(rows) - 1}, the provenance's is {last_epoch}")
    return rows


def saved_metrics_rows(run_dir: Path, saved_state: dict) -> list[dict]:
    """The metrics rows up to the checkpoint's epoch: its own copy (checkpoints written before they
    kept one: metrics.csv's rows up to that epoch)."""
    if "metrics_rows" in saved_state:
        return saved_state["metrics_rows"]
    return [row for row in read_metrics(run_dir / "metrics.csv") if float(row["epoch"]) <= saved_state["epoch"]]


def loss_means(losses: list) -> dict:
    """The epoch's mean of each logged loss term (the actor's over the updates that computed it)."""
    def mean(keys: tuple[str, ...]) -> float:
        values = [out[key] for out in losses for key in keys if key in out]
        return torch.stack(values).mean().item() if values else float("nan")

    means = {"loss_actor": mean(("loss_actor",)), "loss_critic": mean(("loss_value", "loss_qvalue")),
             "mean_q": mean(("pred_value",))}
    # Behaviour cloning (algo.bc_weight > 0): its loss, and the share of demo rows the Q-filter let through.
    means.update({key: mean((key,)) for key in ("bc_loss", "bc_accepted") if any(key in out for out in losses)})
    return means


def _span(epochs: list[float]) -> str:
    shown = ", ".join(f"{e:g}" for e in epochs[:6])
    return shown + (", ..." if len(epochs) > 6 else "")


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


def _recent_successes(stop, rows: list[dict], cloned_success: float | None) -> list[float]:
    """The last ``stop.consecutive`` evaluation successes; with ``stop.count_cloned``, the cloned
    actor's evaluation (before the first episode) comes first in the sequence."""
    successes = [float(row["eval_success"]) for row in rows]
    if stop.get("count_cloned") and cloned_success is not None:
        successes = [cloned_success, *successes]
    return successes[-stop.consecutive:]


def _solved(stop, recent: list[float]) -> bool:
    # Runs made before evaluate() counted its successes logged float32 means (36 of 40 as
    # 0.89999998): a share within SHARE_TOLERANCE of the bar is at it (plot.py reads them alike).
    return stop.success is not None and len(recent) == stop.consecutive and min(recent) >= stop.success - SHARE_TOLERANCE


def stop_rule_met(stop, rows: list[dict], cloned_success: float | None = None) -> str | None:
    """Why the run should stop now (``stop`` in conf/train.yaml), or None to go on.

    ``rows``: the metrics so far (numbers, or their text when read back on resume);
    ``cloned_success``: the cloned actor's evaluation, if the run cloned one.
    """
    if not rows:  # the cloned actor's evaluation alone never ends a run: its record needs an epoch
        return None
    if stop.max_env_steps is not None and float(rows[-1]["env_steps"]) >= stop.max_env_steps:
        return f"env-step budget {stop.max_env_steps} reached"
    if _solved(stop, _recent_successes(stop, rows, cloned_success)):
        counted = " (the first of them the cloned actor's, before any episode)" if len(rows) < stop.consecutive else ""
        return f"eval success >= {stop.success} on {stop.consecutive} evaluations in a row{counted}"
    return None


def run_summary(task: str, stop, rows: list[dict], setup_s: float | None = None,
                cloned_success: float | None = None) -> str:
    """The one line a run ends with: solved (its success stop rule met on its last evaluations) or
    not, after how many env steps and minutes; ``setup_s``: the seconds spent before the first
    epoch (the demo buffer's augmentation and cloning), told beside the training's."""
    if not rows:
        return f"{task}: no epoch trained"
    last, best = rows[-1], max(float(row["eval_success"]) for row in rows)
    minutes = float(last["wall_clock_s"]) / 60
    cost = f"{int(float(last['env_steps'])):,} env steps and {minutes:.1f} min of training"
    if setup_s:
        cost += f" (+{setup_s / 60:.1f} min making the demo buffer)"
    recent = _recent_successes(stop, rows, cloned_success)
    if _solved(stop, recent):
        where = "in the last evaluations" if len(rows) < stop.consecutive else f"in the last {stop.consecutive} epochs"
        return (f"{task} SOLVED: evaluation success {', '.join(f'{s:.2f}' for s in recent)} {where} "
                f"(bar {stop.success:g}), after {cost}")
    return f"{task} not solved: final evaluation success {float(last['eval_success']):.2f} (best {best:.2f}), after {cost}"
