"""Reading records back: every ``metrics.csv`` below some directories, as one dict of columns per
seed grouped by the experiment named in its run's ``train_config.yaml`` (a training run directory,
or its record under results/; records filed as "cut" left out unless asked), and another code's
curve (docs/reference/) as columns like a run's.
"""

from __future__ import annotations

import csv
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from torchrl_demoaug.learner.metrics import read_metrics

SHARE_COLUMNS = ("eval_success", "train_success")


def experiment_name(cfg) -> str:
    # Runs made before experiments carried a name: label them as the presets do.
    if OmegaConf.select(cfg, "name") is not None:
        return str(cfg.name)
    if cfg.demo.source == "none":
        return f"{cfg.env.task}_baseline"
    return f"{cfg.env.task}_{cfg.demo.source}_{OmegaConf.select(cfg, 'demo.name', default=cfg.env.task)}"


def is_cut(run_dir: Path) -> bool:
    provenance = run_dir / "provenance.json"
    return provenance.is_file() and json.loads(provenance.read_text()).get("status") == "cut"


def setup_seconds(run_dir: Path) -> float:
    """What the run spent before its first epoch (making the demo buffer, cloning), from its
    provenance; 0 for records made before it was kept."""
    provenance = run_dir / "provenance.json"
    segments = json.loads(provenance.read_text()).get("segments") if provenance.is_file() else None
    return float((segments or [{}])[0].get("setup_s") or 0.0)


def load_runs(roots: list[Path], include_cut: bool = False) -> dict[str, list[dict[str, np.ndarray]]]:
    """``{experiment name: [one dict of columns per seed]}``."""
    runs = defaultdict(list)
    for root in roots:
        for path in sorted(root.rglob("metrics.csv")):
            if not include_cut and is_cut(path.parent):
                print(f"left out (cut): {path.parent}")
                continue
            try:
                rows = read_metrics(path)
                cfg = OmegaConf.load(path.parent / "train_config.yaml")
            except (ValueError, OSError) as error:  # one bad record does not hide every figure of its tree
                print(f"left out (unreadable): {error}")
                continue
            if rows:
                columns = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
                for key in SHARE_COLUMNS:
                    # Older runs logged float32 means (36 of 40 as 0.89999998): read them as the shares they are.
                    columns[key] = np.round(columns[key], 6)
                columns["wall_clock_with_buffer_s"] = columns["wall_clock_s"] + setup_seconds(path.parent)
                columns["record"] = path.parent  # where final_policies reads evaluation.json and provenance.json
                runs[experiment_name(cfg)].append(columns)
    if not runs:
        raise SystemExit(f"no metrics.csv under {', '.join(map(str, roots))}")
    return runs


EPISODE_STEPS = 50  # push and pick-and-place, in both codes


def load_reference(path: Path, episodes_per_epoch: int) -> dict[str, np.ndarray]:
    """Columns like a run's: the seed mean of the reference's success after each of its epochs."""
    with path.open() as f:
        rows = list(csv.DictReader(f))
    seeds = [k for k in rows[0] if k != "epoch"] if rows else []
    if not seeds or "epoch" not in rows[0]:
        raise SystemExit(f"{path}: a reference needs an 'epoch' column and one success column per seed")
    try:
        epoch = np.array([float(r["epoch"]) for r in rows])
        success = np.array([[float(r[k]) for k in seeds] for r in rows])
    except ValueError as error:
        raise SystemExit(f"{path}: not a number in the reference ({error})")
    episodes = (epoch + 1) * episodes_per_epoch
    return {"episodes": episodes, "env_steps": episodes * EPISODE_STEPS, "mean": success.mean(1),
            "std": success.std(1), "seeds": len(seeds)}
