"""The demonstration buffer on disk: a memory-mapped TensorDict of episodes plus a metadata file.

A buffer is a directory: TensorDict's memmap layout (one ``.memmap`` file per
tensor, ``meta.json`` files) and ``demo_buffer.json`` with this project's
metadata (format version, task, demonstration source, noise ranges,
attempts, successes). It is written into a temporary directory beside the
target and renamed into place, so a crash never leaves a half-written buffer
under the target name.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from tensordict import TensorDict

BUFFER_FORMAT = "torchrl_demoaug.demo_buffer"
BUFFER_VERSION = 1
METADATA_FILE = "demo_buffer.json"
# The keys of a transition the learner reads (TorchRL collector layout); the
# replay buffer (learner/replay.py) keeps exactly these.
TRANSITION_KEYS = (
    "observation",
    "achieved_goal",
    "desired_goal",
    "action",
    ("next", "observation"),
    ("next", "achieved_goal"),
    ("next", "desired_goal"),
    ("next", "reward"),
    ("next", "done"),
    ("next", "terminated"),
    ("next", "truncated"),
)
# The keys every stored episode carries ([E, T] batch): the transition keys plus
# the collector's episode counter and the success flag.
EPISODE_KEYS = TRANSITION_KEYS + ("episode", ("next", "is_success"))


def save_demo_buffer(episodes: TensorDict, path: str | os.PathLike, metadata: dict) -> Path:
    """Write ``episodes [E, T]`` memory-mapped under ``path`` (replacing any buffer there) with ``metadata``."""
    path = Path(path)
    missing = [key for key in EPISODE_KEYS if key not in episodes.keys(include_nested=True)]
    if missing:
        raise ValueError(f"episodes lack the key(s) {missing}")
    if episodes.batch_dims != 2:
        raise ValueError(f"episodes must have batch size [E, T], got {list(episodes.batch_size)}")
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"))
    try:
        staging.chmod(0o755)  # mkdtemp makes it private; a buffer is an ordinary shared directory
        episodes.memmap(prefix=staging, num_threads=0)
        header = {
            "format": BUFFER_FORMAT,
            "version": BUFFER_VERSION,
            "n_episodes": int(episodes.batch_size[0]),
            "episode_steps": int(episodes.batch_size[1]),
            **metadata,
        }
        (staging / METADATA_FILE).write_text(json.dumps(header, indent=2, allow_nan=False) + "\n")
        _swap_into_place(staging, path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return path


def _swap_into_place(staging: Path, path: Path) -> None:
    """Rename ``staging`` to ``path``; an existing buffer is moved aside first and removed only afterwards."""
    if not path.exists():
        os.rename(staging, path)
        return
    if not (path / METADATA_FILE).is_file():
        raise FileExistsError(f"{path} exists and is not a demo buffer; refusing to replace it")
    retired = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.old."))
    os.rename(path, retired / "buffer")
    os.rename(staging, path)
    shutil.rmtree(retired)


def load_demo_buffer(path: str | os.PathLike) -> tuple[TensorDict, dict]:
    """The episodes (memory-mapped, batch ``[E, T]``) and metadata of a buffer written by ``save_demo_buffer``."""
    path = Path(path)
    meta_path = path / METADATA_FILE
    if not meta_path.is_file():
        raise FileNotFoundError(f"{path} is not a demo buffer (no {METADATA_FILE})")
    metadata = json.loads(meta_path.read_text())
    if metadata.get("format") != BUFFER_FORMAT or metadata.get("version") != BUFFER_VERSION:
        raise ValueError(
            f"{meta_path}: format {metadata.get('format')!r} version {metadata.get('version')!r}, "
            f"this code reads {BUFFER_FORMAT!r} version {BUFFER_VERSION}"
        )
    return TensorDict.load_memmap(path), metadata
