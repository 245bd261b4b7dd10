"""The results queue's runs: each run of an arm (a preset of conf/exp) and seed, where it lives and
whether it is complete, resumable or new; the shared demo buffer an arm reads, made once; a run
started (or resumed with the config it saved) as ``scripts/train.py`` in a child process, and
filed by ``scripts/results.py`` when it ends on its own.

The children run this checkout's scripts with this checkout first on PYTHONPATH
(``torchrl_demoaug.checkout``): the queue, its config and the code its runs train with are one
checkout's.
"""

from __future__ import annotations

import fcntl
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from hydra import compose, initialize_config_dir

from torchrl_demoaug.checkout import CONF_DIR, REPO_DIR, SCRIPTS_DIR
from torchrl_demoaug.demos.buffer import METADATA_FILE
from torchrl_demoaug.demos.tracking import Tracking
from torchrl_demoaug.learner.checkpoint import find_checkpoint
from torchrl_demoaug.learner.demo_sources import tracking_of


@dataclass
class Run:
    arm: str
    seed: int
    directory: Path
    buffer: Path | None = None  # the shared demo buffer it reads, if any
    process: subprocess.Popen | None = field(default=None, repr=False)

    @property
    def log(self) -> Path:
        return self.directory.with_name(self.directory.name + ".log")

    def status(self) -> str:
        """complete, resumable (a checkpoint), or new."""
        provenance = self.directory / "provenance.json"
        if provenance.is_file() and json.loads(provenance.read_text()).get("status") == "complete":
            return "complete"
        if find_checkpoint(self.directory) is not None:
            return "resumable"
        return "new"


def parse_arm(spec: str) -> tuple[str, list[int]]:
    """``ARM:SEEDS`` (``push_drag:0,1,2``; no seeds: seed 0) as the preset's name and its seeds."""
    arm, sep, seeds = spec.partition(":")
    if not (CONF_DIR / "exp" / f"{arm}.yaml").is_file():
        known = sorted(p.stem for p in (CONF_DIR / "exp").glob("*.yaml"))
        raise SystemExit(f"{spec!r}: no preset conf/exp/{arm}.yaml; known: {', '.join(known)}")
    try:
        parsed = [int(s) for s in seeds.split(",")] if sep else [0]
    except ValueError:
        raise SystemExit(f"{spec!r}: seeds must be integers separated by commas, e.g. {arm}:0,1,2") from None
    return arm, parsed


def arm_config(arm: str, overrides: list[str]):
    """The config the arm's runs train with: conf/train.yaml with the preset and the overrides."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose("train", overrides=[f"+exp={arm}", *overrides])


def demo_buffer_command(cfg, root: Path) -> tuple[Path, list[str]] | None:
    """Where the arm's shared demo buffer goes and the command that makes it; None if it reads none.

    Shared: a VR recording's buffer, and a trained agent's (``demo.policy_run``, the non-human
    arm). The scripted oracle's non-human demonstration is made by each run itself.
    """
    demo = cfg.demo
    if demo.get("buffer") or demo.get("randomized", False):  # a randomised buffer is made under each run's own draws
        return None
    if demo.source == "human":
        name = str(demo.name)  # a shipped recording's name, or a demo file's path
        label, source = Path(name).stem, f"demo.name={name}"
    elif demo.source == "non_human" and demo.get("policy_run"):
        run = Path(str(demo.policy_run)).expanduser().resolve()
        if not run.is_dir():
            raise SystemExit(f"demo.policy_run={demo.policy_run}: no such training run directory")
        label, source = f"agent_{run.parent.name}_{run.name}", f"demo.policy_run={run}"
    else:
        return None
    noise, tracking = demo.noise, tracking_of(demo)
    name = f"{cfg.env.task}_{label}_{demo.n_episodes}_{noise.process}_g{cfg.env.gripper_action_scale:g}"
    # Buffers of the default tracking keep the names they were made under; each other setting is named.
    default = Tracking().as_dict()
    name += "".join(f"_{key}{value:g}" if key != "position_gain" else f"_p{value:g}"
                    for key, value in tracking.as_dict().items() if value != default[key])
    retries = int(demo.get("retries", 0))
    name += f"_retries{retries}" if retries else ""
    clock = bool(cfg.env.get("clock", False))
    name += "_clock" if clock else ""
    out = root / "demo_buffers" / name
    command = [
        sys.executable, str(SCRIPTS_DIR / "augment_demo.py"), f"task={cfg.env.task}", source,
        f"n_episodes={demo.n_episodes}", f"gripper_action_scale={cfg.env.gripper_action_scale}",
        f"redraw_solved_starts={cfg.env.redraw_solved_starts}", f"clock={str(clock).lower()}", f"noise.process={noise.process}",
        f"noise.sigma=[{noise.sigma[0]},{noise.sigma[1]}]", f"noise.theta=[{noise.theta[0]},{noise.theta[1]}]",
        *(f"tracking.{key}={str(value).lower()}" for key, value in tracking.as_dict().items()),
        f"retries={retries}", "seed=0", "preview.video_episodes=0", f"out_dir={out}",
    ]
    return out / "buffer", command


def make_shared_buffer(buffer: Path, command: list[str], arm: str) -> None:
    """Make the shared demo buffer unless it is there; one maker at a time (a second queue
    started meanwhile waits for it and then reads its buffer instead of writing over it)."""
    buffer.parent.parent.mkdir(parents=True, exist_ok=True)
    with (buffer.parent.parent / f"{buffer.parent.name}.making").open("a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, however this process ends
        if (buffer / METADATA_FILE).is_file():  # written last: a whole buffer
            return
        print(f"making the demo buffer {buffer.parent} for {arm}", flush=True)
        subprocess.run(command, cwd=REPO_DIR, env=environment(), check=True, stdout=subprocess.DEVNULL)


def environment() -> dict:
    """The children's environment: this checkout first on PYTHONPATH, offscreen rendering, wandb offline."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO_DIR), *filter(None, [env.get("PYTHONPATH")])])
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("WANDB_MODE", "offline")
    return env


def start(run: Run, overrides: list[str]) -> None:
    """Start the run's training in a child process, its output appended to its log: resumed with the
    config it saved if it has a checkpoint, else new from its arm's preset and the queue's overrides."""
    train = [sys.executable, str(SCRIPTS_DIR / "train.py")]
    resuming = run.status() == "resumable"
    if resuming:
        # The saved config holds everything the run started with (scale, epochs, stop rule).
        command = [*train, f"resume={run.directory}"]
    else:
        command = [*train, f"+exp={run.arm}", f"seed={run.seed}", "torch_threads=1", *overrides,
                   f"hydra.run.dir={run.directory}"]
        if run.buffer is not None:
            command.append(f"demo.buffer={run.buffer}")
    run.directory.parent.mkdir(parents=True, exist_ok=True)
    with run.log.open("a") as log:  # the child keeps its own handle on the file
        log.write(f"\n# {time.strftime('%Y-%m-%d %H:%M:%S')}: {' '.join(command)}\n")
        log.flush()
        run.process = subprocess.Popen(command, cwd=REPO_DIR, env=environment(), stdout=log, stderr=subprocess.STDOUT)
    print(f"started {run.arm} seed {run.seed} ({'resumed' if resuming else 'new'}): {run.directory}", flush=True)


def finish(run: Run, into: Path) -> None:
    """Wait for the run's process to end; file its record under ``into`` if the run is complete."""
    code = run.process.wait()
    run.process = None
    if run.status() != "complete":
        print(f"FAILED {run.arm} seed {run.seed} (exit {code}): see {run.log}", flush=True)
        return
    filed = subprocess.run([sys.executable, str(SCRIPTS_DIR / "results.py"), str(run.directory), "--into", str(into)],
                           cwd=Path.cwd(), env=environment(), capture_output=True, text=True, check=False)
    print(f"done {run.arm} seed {run.seed}: {(filed.stdout or filed.stderr).strip()}", flush=True)
