"""Everything a run needs to continue exactly where it stopped, written atomically.

``<run>/checkpoint/`` holds ``state.pt`` (``TrainingState``: networks,
optimisers, normaliser, RNG states, epoch, logger run id, the metrics rows, ...),
``buffer/`` (both storages and the sampler) and ``manifest.json``: every file's size
and SHA-256 and each storage's episode count. A new checkpoint is written beside the
old one, its state read back, and swapped in by renames; the one before it is kept as
``checkpoint.previous`` (keep-last-two, as Orbax and Lightning keep theirs). Loading
verifies the manifest first: a damaged or incomplete checkpoint is refused, naming
the file and what differs, and ``resume_fallback=true`` continues from the previous one.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import logging
import os
import pickle
import shutil
from pathlib import Path
from typing import IO

import torch
from torchrl.checkpoint import GlobalRNGState

STATE_FILE = "state.pt"
MANIFEST_FILE = "manifest.json"
CHECKPOINT_DIRS = ("checkpoint", "checkpoint.previous")  # the newest, and the one before it
log = logging.getLogger(__name__)


class CheckpointDamaged(RuntimeError):
    """A checkpoint whose files are not those its manifest lists."""
LOCK_FILE = ".training"  # held by the process training into the run directory
RUN_FILES = ("metrics.csv", *CHECKPOINT_DIRS)  # what only an existing run leaves


def claim_run_directory(run_dir: Path, new_run: bool) -> IO:
    """Lock ``run_dir`` for this process (released when it ends, however it ends).

    Two processes training into one directory (a queue started twice, a resume
    beside the run itself) would interleave checkpoints and metrics, and a new
    run in an old run's directory would erase its record: both are refused.
    Keep the returned handle open for as long as the run trains.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    handle = (run_dir / LOCK_FILE).open("a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.seek(0)
        owner = handle.read().strip() or "a process"
        handle.close()
        raise RuntimeError(f"{run_dir} is being trained by another process ({owner}); let it finish or stop it first") from None
    held = [name for name in RUN_FILES if (run_dir / name).exists()]
    if new_run and held:
        handle.close()
        raise FileExistsError(f"{run_dir} already holds a run ({', '.join(held)}); continue it with "
                              f"resume={run_dir}, or give the new run another hydra.run.dir")
    handle.seek(0)
    handle.truncate()
    handle.write(f"pid {os.getpid()}\n")
    handle.flush()
    return handle


class TrainingState:
    """What a checkpoint's ``state.pt`` holds, named once, so that saving and restoring can't drift apart.

    ``parts``: every object with ``state_dict``/``load_state_dict`` whose state a
    run needs (loss with its networks and targets, normaliser, optimiser, the
    generated-successes augmenter, ...), under the name it is stored as. Also
    the process-global random streams (torchrl's ``GlobalRNGState``: Python,
    NumPy, torch CPU and, when in use, CUDA), those of ``random_envs`` (envs
    with ``random_state``/``load_random_state`` whose streams run on from epoch
    to epoch, as the evaluation env's), the run's counters, and what a
    policy needs to be rebuilt without the run (``actor``, ``dims``, ``config``).
    """

    def __init__(self, parts: dict, actor, dims: dict, config: dict, random_envs: dict | None = None):
        self.parts = {name: part for name, part in parts.items() if part is not None}
        self.actor, self.dims, self.config = actor, dims, config
        self.rng = GlobalRNGState()
        self.random_envs = random_envs or {}

    def capture(self, **counters) -> dict:
        return {
            **counters,
            **{name: part.state_dict() for name, part in self.parts.items()},
            "rng": self.rng.state_dict(),
            "env_streams": {name: env.random_state() for name, env in self.random_envs.items()},
            "actor": self.actor.state_dict(),
            "dims": self.dims,
            "config": self.config,
        }

    def restore(self, state: dict) -> dict:
        """Load every part; returns the counters. The random streams come back with ``restore_random_streams``."""
        missing = [name for name in self.parts if name not in state]
        if missing:
            raise KeyError(f"the checkpoint holds no state for {', '.join(missing)}: was it written by another kind of run?")
        for name, part in self.parts.items():
            part.load_state_dict(state[name])
        known = {*self.parts, "rng", "env_streams", "actor", "dims", "config", MANIFEST_FILE}
        return {key: value for key, value in state.items() if key not in known}

    def restore_random_streams(self, state: dict) -> None:
        """Put the global and the envs' random streams back where the checkpoint left them.

        Call it last, after everything a resume builds: building a collector
        draws from torch's stream (torchrl runs the policy once), so streams
        restored before it would make a resumed run draw other noise than the
        uninterrupted one.
        """
        self.rng.load_state_dict(state["rng"])
        saved = state.get("env_streams", {})  # absent from checkpoints written before they were kept
        for name, env in self.random_envs.items():
            if name in saved:
                env.load_random_state(saved[name])


def _sha256(path: Path) -> str:
    with path.open("rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def _file_names(directory: Path) -> list[str]:
    """Every file under ``directory`` but the manifest, by relative path."""
    return sorted(str(p.relative_to(directory)) for p in directory.rglob("*") if p.is_file() and p.name != MANIFEST_FILE)


def _files_of(directory: Path) -> dict[str, dict]:
    """Each file's size and SHA-256, by relative path."""
    return {name: {"bytes": (directory / name).stat().st_size, "sha256": _sha256(directory / name)}
            for name in _file_names(directory)}


def _episode_counts(replay_buffer) -> dict[str, int]:
    storage = replay_buffer.storage
    return {"agent": len(storage.agent), "demo": storage.num_demo_episodes()}


def verify_checkpoint(path: Path) -> dict:
    """The manifest of the checkpoint at ``path``, once every file it lists is there with its
    size and checksum and no other file is; else ``CheckpointDamaged`` naming what differs."""
    path = Path(path)
    manifest_path = path / MANIFEST_FILE
    if not manifest_path.is_file():
        raise CheckpointDamaged(f"{path}: no {MANIFEST_FILE} (a checkpoint cut before it was complete)")
    try:
        manifest = json.loads(manifest_path.read_text())
        expected = manifest["files"]
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise CheckpointDamaged(f"{manifest_path}: unreadable ({error})") from None
    for name, want in expected.items():
        file = path / name
        if not file.is_file():
            raise CheckpointDamaged(f"{file}: missing (the manifest lists {want['bytes']} bytes)")
        size = file.stat().st_size
        if size != want["bytes"]:
            raise CheckpointDamaged(f"{file}: {size} bytes, the manifest says {want['bytes']}")
        if _sha256(file) != want["sha256"]:
            raise CheckpointDamaged(f"{file}: its contents differ from the manifest's checksum")
    extra = sorted(set(_file_names(path)) - set(expected))
    if extra:
        raise CheckpointDamaged(f"{path}: files the manifest does not list: {', '.join(extra[:5])}")
    return manifest


def _fsync_tree(directory: Path) -> None:
    for path in directory.rglob("*"):
        if path.is_file():
            with path.open("rb+") as f:
                os.fsync(f.fileno())


def save_checkpoint(run_dir: Path, state: dict, replay_buffer) -> Path:
    """Write, read back and swap in a new checkpoint; the one it replaces becomes ``checkpoint.previous``."""
    final, previous = (Path(run_dir) / name for name in CHECKPOINT_DIRS)
    staging = Path(run_dir) / "checkpoint.writing"
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir(parents=True)
    torch.save({**state, MANIFEST_FILE: True}, staging / STATE_FILE)  # so that a deleted manifest is noticed
    replay_buffer.dumps(staging / "buffer")
    _fsync_tree(staging)
    manifest = {"epoch": state.get("epoch"), "episodes": _episode_counts(replay_buffer), "files": _files_of(staging)}
    (staging / MANIFEST_FILE).write_text(json.dumps(manifest, indent=1) + "\n")
    # Hashed once, just above (verifying them again here would read every file twice per epoch);
    # the state is what a resume unpickles: read back now.
    torch.load(staging / STATE_FILE, weights_only=False)
    # Swap: at every moment at least one complete, verified checkpoint exists.
    if final.exists():
        if previous.exists():
            shutil.rmtree(previous)
        final.rename(previous)
    staging.rename(final)
    return final


def find_checkpoint(run_dir: Path, fallback: bool = False) -> Path | None:
    """The newest checkpoint of a run (``fallback``: the one before it), or None.

    A swap interrupted half-way leaves only ``checkpoint.previous``: it is then the newest."""
    present = [Path(run_dir) / name for name in CHECKPOINT_DIRS if (Path(run_dir) / name / STATE_FILE).is_file()]
    if fallback:
        return present[1] if len(present) > 1 else None
    return present[0] if present else None


def load_checkpoint(path: Path, replay_buffer) -> dict:
    """The checkpoint's state, its storages loaded into ``replay_buffer``, once both match its manifest."""
    path = Path(path)
    manifest = verify_checkpoint(path) if (path / MANIFEST_FILE).is_file() else None
    try:
        state = torch.load(path / STATE_FILE, weights_only=False)
    except (RuntimeError, EOFError, OSError, ValueError, pickle.UnpicklingError) as error:  # what torch raises for a cut file
        raise CheckpointDamaged(f"{path / STATE_FILE}: unreadable ({type(error).__name__}: {error})") from None
    if manifest is None:
        if state.get(MANIFEST_FILE):
            raise CheckpointDamaged(f"{path}: {MANIFEST_FILE} is missing (this checkpoint was written with one)")
        log.warning("%s has no %s (written before checkpoints had one): loaded unverified", path, MANIFEST_FILE)
    replay_buffer.loads(path / "buffer")
    if manifest is not None:
        loaded = _episode_counts(replay_buffer)
        if loaded != manifest["episodes"]:
            raise CheckpointDamaged(f"{path / 'buffer'}: the storages hold {loaded} episodes, the manifest {manifest['episodes']}")
    return state


def load_run_policy(run_dir: Path, device: str = "cpu"):
    """The deterministic policy (normaliser + actor) of a training run's last checkpoint, with the run's config.

    Returns ``(policy, config, epoch)``; ``policy`` is a TensorDictModule reading
    ``observation`` and ``desired_goal`` and writing ``action``: it runs on the
    simulated and on the hardware env alike. For the policy alone, from a run
    or any other policy file, use ``torchrl_demoaug.hardware.load_policy``.
    """
    checkpoint = find_checkpoint(run_dir)
    if checkpoint is None:
        raise FileNotFoundError(f"{run_dir} has no checkpoint: pass the directory of a training run")
    state = torch.load(checkpoint / STATE_FILE, map_location=device, weights_only=False)
    return policy_from_state(state, device), state["config"], state["epoch"]


def policy_from_state(state: dict, device: str = "cpu"):
    """Rebuild the deterministic policy from a checkpoint's ``state.pt`` dict."""
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.agent import make_agent

    missing = {"actor", "normalizer", "dims", "config"} - set(state)
    if missing:
        raise KeyError(f"not a training checkpoint: missing {sorted(missing)}")
    dims = state["dims"]
    agent = make_agent(dims["obs"], dims["goal"], dims["action"], OmegaConf.create(state["config"]).algo)
    agent.normalizer.load_state_dict(state["normalizer"])
    agent.actor.load_state_dict(state["actor"])
    return agent.to(device).policy
