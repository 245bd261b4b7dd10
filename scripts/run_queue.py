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
import signal
import sys
import time
from pathlib import Path

# The queue, the config it composes and the runs it starts are this script's checkout.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from torchrl_demoaug.records.run_queue import (
    Run,
    arm_config,
    demo_buffer_command,
    finish,
    make_shared_buffer,
    parse_arm,
    start,
)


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
