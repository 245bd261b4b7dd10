"""Starting or continuing a training run: the config it trains with and the checkpoint it goes on from.

A new run trains with Hydra's composed config, refusing an added key nothing reads. A resume
(``resume=<run dir>``) rebuilds the config the run saved (keys added to conf/ since take their
defaults) with only the overrides that change how long and on what the run goes on, never what
it is, and continues from its newest checkpoint, or the one before it when asked.
"""

from __future__ import annotations

import difflib
import logging
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from torchrl_demoaug.learner.checkpoint import CheckpointDamaged, find_checkpoint, load_checkpoint

log = logging.getLogger(__name__)


# On resume, what may change: how long and on what the run goes on, never what it is.
RESUME_SAFE_KEYS = ("epochs", "stop", "video_every", "torch_threads", "device", "logger", "resume_fallback")


def run_changing_overrides(overrides: list[str]) -> list[str]:
    """The overrides a resume refuses: any but of ``RESUME_SAFE_KEYS``, and every added or deleted key."""
    return [o for o in overrides if o.startswith(("+", "~")) or o.split("=", 1)[0].split(".")[0] not in RESUME_SAFE_KEYS]


def refuse_added_keys(overrides: list[str], groups: set[str], cfg: DictConfig) -> None:
    """``+key=value`` adds a key: unless ``key`` is a config group (``+exp=...``), nothing reads it
    (``+epoch=3``, Hydra's own hint for the typo ``epoch=3``, would train the default epochs)."""
    for override in overrides:
        key = override.lstrip("+").split("=", 1)[0]
        if override.startswith("+") and key not in groups:
            known = [k for k, _ in _flat_items(cfg) if k != key]  # the added key itself is in cfg
            close = difflib.get_close_matches(key, known, n=1)
            hint = f"; did you mean {close[0]}={override.split('=', 1)[-1]}?" if close else ""
            raise ValueError(f"{override}: train.py reads no key {key!r}{hint}")


def _flat_items(cfg, prefix: str = ""):
    for key, value in cfg.items():
        name = f"{prefix}{key}"
        yield name, value
        if isinstance(value, DictConfig):
            yield from _flat_items(value, name + ".")


def run_config(cfg: DictConfig) -> tuple[DictConfig, Path, bool, list[str]]:
    """The config to train with, the run directory, whether this is a resume, and the overrides
    a resume applies (recorded in the provenance)."""
    hydra_cfg = hydra.core.hydra_config.HydraConfig.get()
    overrides = [o for o in hydra_cfg.overrides.task if not o.startswith("resume=")]
    if not cfg.resume:
        refuse_added_keys(overrides, set(hydra_cfg.runtime.choices), cfg)
        return cfg, Path(hydra_cfg.runtime.output_dir), False, []
    run_dir = Path(cfg.resume)
    if not (run_dir / "train_config.yaml").is_file():
        raise FileNotFoundError(f"resume={run_dir}: no train_config.yaml there; pass the directory of a run")
    saved = OmegaConf.load(run_dir / "train_config.yaml")
    changing = run_changing_overrides(overrides)
    if changing:
        raise ValueError(f"resume={run_dir}: {', '.join(changing)} would change what the run is; on resume only "
                         f"{', '.join(RESUME_SAFE_KEYS)} may change (start a new run for the rest)")
    # Keys added to conf/ since the run was saved take their defaults; everything the run saved wins.
    defaults = OmegaConf.create(OmegaConf.to_container(cfg))
    return OmegaConf.merge(defaults, saved, OmegaConf.from_dotlist(overrides)), run_dir, True, overrides


def resume_checkpoint(run_dir: Path, fallback: bool) -> Path | None:
    """The checkpoint a resume continues from: the newest, or with ``fallback`` the one before it."""
    checkpoint = find_checkpoint(run_dir, fallback=fallback)
    if fallback and checkpoint is None:
        raise FileNotFoundError(f"resume_fallback=true: {run_dir} keeps no checkpoint before its newest")
    if fallback:
        log.warning("resuming from the checkpoint before the newest: %s", checkpoint)
    return checkpoint


def load_verified_checkpoint(checkpoint: Path, buffer, run_dir: Path) -> dict:
    try:
        return load_checkpoint(checkpoint, buffer)
    except CheckpointDamaged as error:
        previous = find_checkpoint(run_dir, fallback=True)
        fix = (f"resume_fallback=true continues from {previous}" if previous is not None and previous != checkpoint
               else "no earlier checkpoint is kept: start the run again")
        raise CheckpointDamaged(f"{error}; {fix}") from None
