"""Per-epoch metrics: a CSV file always, wandb (through torchrl's logger) when enabled.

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
