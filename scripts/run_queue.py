"""Results runs as a queue: a few at a time on this machine, resumed where a session left them.

    python scripts/run_queue.py push_drag:0,1,2 push_baseline:0,1,2 --parallel 3 \\
        -- scale=paper epochs=40 video_every=0 stop.success=0.9 stop.max_env_steps=2500000

Each ``ARM:SEEDS`` is a preset of conf/exp and its seeds; the overrides after
``--`` go to every run. A run lives in ``<root>/<task>/<arm>/seed<k>`` (its
log beside it, ``seed<k>.log``) and trains with ``torch_threads=1``, so
``--parallel`` runs share the cores without spinning against each other. The
queue, run again after a session ended, skips runs that are complete,
resumes those with a checkpoint (with the config they saved) and starts the
rest. Arms with a human demo buffer share one buffer per recording, and a
non-human arm one per trained agent (``-- demo.policy_run=<run dir>``), made
once by scripts/augment_demo.py under ``<root>/demo_buffers`` (as the paper
code shared one buffer file across its seeds). A run that ends on its own is
filed under ``--into`` by scripts/results.py; one cut by the session is not
(file it by hand, it is then marked "cut").

The code that runs is this script's checkout (its directory is put first on
PYTHONPATH): run the queue from a checkout of the commit the results are
for, e.g. a ``git worktree`` outside the work tree.
"""

from __future__ import annotations

import argparse
import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from hydra import compose, initialize_config_dir

from torchrl_demoaug.demos.buffer import METADATA_FILE
from torchrl_demoaug.demos.tracking import Tracking
from torchrl_demoaug.learner.checkpoint import find_checkpoint
from torchrl_demoaug.learner.demo_sources import tracking_of

ROOT = Path(__file__).resolve().parents[1]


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
    arm, sep, seeds = spec.partition(":")
    if not (ROOT / "conf" / "exp" / f"{arm}.yaml").is_file():
        known = sorted(p.stem for p in (ROOT / "conf" / "exp").glob("*.yaml"))
        raise SystemExit(f"{spec!r}: no preset conf/exp/{arm}.yaml; known: {', '.join(known)}")
    try:
        parsed = [int(s) for s in seeds.split(",")] if sep else [0]
    except ValueError:
        raise SystemExit(f"{spec!r}: seeds must be integers separated by commas, e.g. {arm}:0,1,2") from None
    return arm, parsed


def arm_config(arm: str, overrides: list[str]):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("train", overrides=[f"+exp={arm}", *overrides])


def demo_buffer_command(cfg, root: Path) -> tuple[Path, list[str]] | None:
    """Where the arm's shared demo buffer goes and the command that makes it; None if it reads none.

    Shared: a VR recording's buffer, and a trained agent's (``demo.policy_run``, the non-human
    arm). The scripted oracle's non-human demonstration is made by each run itself.
    """
    demo = cfg.demo
    if demo.get("buffer"):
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
    out = root / "demo_buffers" / name
    command = [
        sys.executable, str(ROOT / "scripts" / "augment_demo.py"), f"task={cfg.env.task}", source,
        f"n_episodes={demo.n_episodes}", f"gripper_action_scale={cfg.env.gripper_action_scale}",
        f"redraw_solved_starts={cfg.env.redraw_solved_starts}", f"noise.process={noise.process}",
        f"noise.sigma=[{noise.sigma[0]},{noise.sigma[1]}]", f"noise.theta=[{noise.theta[0]},{noise.theta[1]}]",
        *(f"tracking.{key}={str(value).lower()}" for key, value in tracking.as_dict().items()),
        "seed=0", "preview.video_episodes=0", f"out_dir={out}",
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
        subprocess.run(command, cwd=ROOT, env=environment(), check=True, stdout=subprocess.DEVNULL)


def environment() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("WANDB_MODE", "offline")
    return env


def start(run: Run, overrides: list[str]) -> None:
    train = [sys.executable, str(ROOT / "scripts" / "train.py")]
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
        run.process = subprocess.Popen(command, cwd=ROOT, env=environment(), stdout=log, stderr=subprocess.STDOUT)
    print(f"started {run.arm} seed {run.seed} ({'resumed' if resuming else 'new'}): {run.directory}", flush=True)


def finish(run: Run, into: Path) -> None:
    code = run.process.wait()
    run.process = None
    if run.status() != "complete":
        print(f"FAILED {run.arm} seed {run.seed} (exit {code}): see {run.log}", flush=True)
        return
    filed = subprocess.run([sys.executable, str(ROOT / "scripts" / "results.py"), str(run.directory), "--into", str(into)],
                           cwd=Path.cwd(), env=environment(), capture_output=True, text=True, check=False)
    print(f"done {run.arm} seed {run.seed}: {(filed.stdout or filed.stderr).strip()}", flush=True)


def interrupted(signum, frame) -> None:
    raise KeyboardInterrupt


def main() -> None:
    argv = sys.argv[1:]
    overrides = argv[argv.index("--") + 1:] if "--" in argv else []
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("arms", nargs="+", metavar="ARM:SEEDS")
    parser.add_argument("--parallel", type=int, default=3, help="runs at once (2-3 on 2 cores)")
    parser.add_argument("--root", type=Path, default=Path("~/runs"), help="where run directories and demo buffers live")
    parser.add_argument("--into", type=Path, default=Path("results"), help="where finished runs are filed")
    args = parser.parse_args(argv[: argv.index("--")] if "--" in argv else argv)
    if args.parallel < 1:
        parser.error(f"--parallel must be >= 1, got {args.parallel}")
    root, into = args.root.expanduser().resolve(), args.into.resolve()

    runs: list[Run] = []
    for spec in args.arms:
        arm, seeds = parse_arm(spec)
        cfg = arm_config(arm, overrides)  # a bad override fails here, before anything runs
        buffer = demo_buffer_command(cfg, root)
        if buffer is not None:
            make_shared_buffer(*buffer, arm)
        runs += [Run(arm, seed, root / cfg.env.task / arm / f"seed{seed}", buffer[0] if buffer else None) for seed in seeds]

    waiting = []
    for run in runs:
        if run.status() == "complete":
            print(f"complete already: {run.arm} seed {run.seed}", flush=True)
        else:
            waiting.append(run)
    active: list[Run] = []
    signal.signal(signal.SIGTERM, interrupted)  # a kill of the queue stops its runs too (they resume next time)
    try:
        while waiting or active:
            while waiting and len(active) < args.parallel:
                run = waiting.pop(0)
                start(run, overrides)
                active.append(run)
            time.sleep(5)
            for run in [r for r in active if r.process.poll() is not None]:
                active.remove(run)
                finish(run, into)
    except KeyboardInterrupt:
        for run in active:
            run.process.terminate()
        for run in active:
            run.process.wait()
            print(f"stopped {run.arm} seed {run.seed}: resumable from its last checkpoint", flush=True)
        raise SystemExit(130) from None


if __name__ == "__main__":
    main()
