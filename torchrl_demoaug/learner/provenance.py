"""Where a run's numbers come from: ``<run>/provenance.json``, kept beside its metrics.

It records the code (git commit, and whether the tree had uncommitted
changes), the command, the machine (cores, torch threads, device) and the
versions of the packages the numbers depend on (MuJoCo's physics changes
between releases: docs/ENVIRONMENTS.md, "MuJoCo versions"), each
stretch of time the run trained (a resumed run adds one), and whether it is
still running, finished all its epochs, or met its stop rule. A run killed
mid-way keeps status "running": ``scripts/results.py record`` files such a
run as "cut". Written atomically after every epoch.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import mujoco
import tensordict
import torch
import torchrl

FILE = "provenance.json"
PACKAGE_DIR = Path(__file__).resolve().parents[1]


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(PACKAGE_DIR), *args], capture_output=True, text=True, timeout=10, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def cpu_model() -> str | None:
    """The processor's name (Linux's /proc/cpuinfo, else what Python reports): wall-clock times of
    two records compare only on the same processor, and machines of one kind differ."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def code_version() -> dict:
    """The commit of the code that runs, and whether its tree differs from it (None outside a git checkout)."""
    commit = _git("rev-parse", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {"git_commit": commit, "git_dirty": None if status is None else bool(status)}


def _refuse_other_physics(record: dict, path: Path) -> None:
    """A run resumed under another MuJoCo release would splice two physics into one curve."""
    recorded = record["segments"][-1]["machine"].get("mujoco") if record["segments"] else None
    if recorded is not None and recorded != mujoco.__version__:
        raise RuntimeError(
            f"{path}: this run trained with mujoco {recorded}, this process has mujoco {mujoco.__version__}; "
            f"resume it with `pip install mujoco=={recorded}`, or start a new run"
        )


def refuse_resume_under_other_physics(run_dir: Path) -> None:
    """The same check, before a resume spends minutes building envs and loading its buffer."""
    path = Path(run_dir) / FILE
    if path.is_file():
        _refuse_other_physics(json.loads(path.read_text()), path)


class RunProvenance:
    def __init__(self, run_dir: Path, device: str, resuming: bool, torch_threads: int, setup_s: float | None = None,
                 overrides: list[str] | None = None, cloned_success: float | None = None):
        """Nothing is written until the first epoch of this stretch ends: a launch that fails before
        then leaves the run's record as it was. ``overrides``: what a resume changed (train.py allows
        the safe keys only). ``torch_threads``: the intra-op threads the updates run on (train.py collects on one and
        sets the updates' count per phase, so the process's count at any one moment would not tell).
        ``setup_s``: the seconds this stretch spent before its first epoch (making the demo buffer and
        cloning it); ``cloned_success``: the cloned actor's evaluation, when this stretch cloned one."""
        self.path = Path(run_dir) / FILE
        if resuming and self.path.is_file():
            self.record = json.loads(self.path.read_text())
            _refuse_other_physics(self.record, self.path)
        else:
            self.record = {"segments": []}
        self.record.update(status="running", stop_reason=None)
        self.record["segments"].append(
            {
                **code_version(),
                "command": " ".join(["python", *sys.argv]),
                "machine": {
                    "hostname": platform.node(),
                    "cpu_model": cpu_model(),
                    "cpu_cores": os.cpu_count(),
                    "torch_threads": torch_threads,
                    "device": device,
                    "torch": torch.__version__,
                    "torchrl": torchrl.__version__,
                    "tensordict": tensordict.__version__,
                    "mujoco": mujoco.__version__,
                },
                # Whether the run had the machine to itself: the 1-minute load average (about the
                # run's own threads when alone) when it started and the highest seen at an epoch's end.
                "load_average_at_start": round(os.getloadavg()[0], 2),
                "max_load_average": None,
                "setup_s": None if setup_s is None else round(setup_s, 1),
                "cloned_eval_success": cloned_success,
                "overrides": list(overrides or []),
                "started": _now(),
                "ended": None,
                "first_epoch": None,
                "last_epoch": None,
            }
        )

    def epoch_done(self, epoch: int) -> None:
        segment = self.record["segments"][-1]
        if segment["first_epoch"] is None:
            segment["first_epoch"] = epoch
        segment["last_epoch"] = epoch
        load = round(os.getloadavg()[0], 2)
        segment["max_load_average"] = max(segment.get("max_load_average") or 0.0, load)
        segment["ended"] = _now()
        self._write()

    def finish(self, reason: str) -> None:
        """The run ended on its own: all epochs done, or its stop rule met (``reason`` says which).
        A resume that trained no epoch (its run had met its stop rule already) adds no stretch."""
        segments = self.record["segments"]
        if segments[-1]["first_epoch"] is None and len(segments) > 1:
            segments.pop()
        self.record["segments"][-1]["ended"] = _now()
        self.record.update(status="complete", stop_reason=reason)
        self._write()

    def _write(self) -> None:
        staging = self.path.with_suffix(".json.writing")
        staging.write_text(json.dumps(self.record, indent=2) + "\n")
        staging.replace(self.path)
