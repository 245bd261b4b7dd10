"""Filing a training run's record under results/: the part of a run that is kept in git.

A record is ``<into>/<task>/<experiment>/seed<k>/`` with the run's ``metrics.csv``, its resolved
``train_config.yaml`` and its ``provenance.json`` (code, command, machine, time) and, for a run
that read a demo buffer made beforehand (``demo.buffer``), that buffer's ``demo_buffer.json``, and
the final policy's ``evaluation.json`` / ``transfer.json`` (``scripts/evaluate.py --save``) when
they scored the run's last epoch; never its checkpoint, buffer or videos. A run that has not ended
on its own is filed with status "cut". Filing the same run again replaces its record; a record of
a different run at the same place is refused unless asked to replace it.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from omegaconf import OmegaConf

from torchrl_demoaug.learner.evaluation import EVALUATION_FILE, TRANSFER_FILE
from torchrl_demoaug.learner.metrics import read_metrics

RECORD_FILES = ("metrics.csv", "train_config.yaml")
DEMO_BUFFER_FILE = "demo_buffer.json"  # torchrl_demoaug.demos.augment.save_demo_buffer's metadata


def demo_buffer_metadata(run_dir: Path) -> Path | None:
    """The metadata file of the demo buffer the run read (``demo.buffer``), if it had one."""
    buffer = OmegaConf.load(run_dir / "train_config.yaml").get("demo", {}).get("buffer")
    if not buffer:
        return None
    metadata = Path(buffer).expanduser() / DEMO_BUFFER_FILE
    if not metadata.is_file():
        raise SystemExit(f"{run_dir} read the demo buffer {buffer}, whose {DEMO_BUFFER_FILE} is gone: the record would not say what it learned from")
    return metadata


def final_evaluation(run_dir: Path, name: str = EVALUATION_FILE) -> Path | None:
    """The run's ``evaluation.json`` or ``transfer.json`` (``evaluate.py --save``), if it scored the
    run's last epoch; a stale one is refused."""
    path = run_dir / name
    if not path.is_file():
        return None
    last_epoch = int(float(read_metrics(run_dir / "metrics.csv")[-1]["epoch"]))
    scored = json.loads(path.read_text()).get("epoch")
    if scored != last_epoch:
        raise SystemExit(f"{path} scored the checkpoint of epoch {scored}, but the run's last epoch is {last_epoch}: "
                         f"run scripts/evaluate.py {run_dir} --episodes 200 --save again")
    return path


def record_dir(run_dir: Path, into: Path) -> Path:
    cfg = OmegaConf.load(run_dir / "train_config.yaml")
    return into / cfg.env.task / str(cfg.name) / f"seed{cfg.seed}"


def run_identity(provenance: dict) -> str:
    """A run is known by when its first stretch started."""
    return provenance["segments"][0]["started"]


def file_record(run_dir: Path, into: Path, replace: bool = False) -> tuple[Path, str]:
    """Copy ``run_dir``'s record under ``into``; returns where it went and its status."""
    missing = [name for name in (*RECORD_FILES, "provenance.json") if not (run_dir / name).is_file()]
    if missing:
        raise SystemExit(f"{run_dir}: not a training run directory with provenance (missing {', '.join(missing)})")
    provenance = json.loads((run_dir / "provenance.json").read_text())
    last_epochs = [segment["last_epoch"] for segment in provenance["segments"] if segment.get("last_epoch") is not None]
    read_metrics(run_dir / "metrics.csv", last_epochs[-1] if last_epochs else None)  # raises naming what is wrong
    demo_metadata = demo_buffer_metadata(run_dir)
    evaluations = [path for path in (final_evaluation(run_dir, name) for name in (EVALUATION_FILE, TRANSFER_FILE)) if path]
    if provenance["status"] != "complete":
        provenance["status"] = "cut"
    target = record_dir(run_dir, into)
    existing = target / "provenance.json"
    if (existing.is_file() and not replace
            and run_identity(json.loads(existing.read_text())) != run_identity(provenance)):
        raise SystemExit(f"{target} holds the record of another run; pass --replace to overwrite it")
    staging = target.with_name(target.name + ".writing")
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir(parents=True)
    for name in RECORD_FILES:
        shutil.copy2(run_dir / name, staging / name)
    if demo_metadata is not None:
        shutil.copy2(demo_metadata, staging / DEMO_BUFFER_FILE)
    for evaluation in evaluations:
        shutil.copy2(evaluation, staging / evaluation.name)
    (staging / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")
    if target.exists():
        shutil.rmtree(target)
    staging.rename(target)
    return target, provenance["status"]
