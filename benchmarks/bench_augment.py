"""Measure the demonstration augmentation: success share per shipped demo and noise level, and generation speed.

    python benchmarks/bench_augment.py                     # both tables (a few minutes on 2 cores)
    python benchmarks/bench_augment.py --skip-speed        # success shares only
    python benchmarks/bench_augment.py --tracking          # also the tracking choices against the authors'
    python benchmarks/bench_augment.py --attempts 64 --repeats 1   # quick look
    python benchmarks/bench_augment.py --demos stack --skip-speed  # one demo's shares
    python benchmarks/bench_augment.py --attempts 512 --skip-speed --default-noise-only  # shares and why attempts fail
    python benchmarks/bench_augment.py --path-options --attempts 512 --skip-shares --skip-speed  # what each path option buys
    python benchmarks/bench_augment.py --retries 0 2 --attempts 512 --skip-shares --skip-speed  # retried draws
    python benchmarks/bench_augment.py --recordings my/*.txt --attempts 256 --skip-shares --skip-speed  # your recordings
    python benchmarks/bench_augment.py --recordings my/*.txt --with-option max_action=0.6 --skip-shares --skip-speed  # and one option more
    python benchmarks/bench_augment.py --handover --demos stack --skip-shares --skip-speed  # pre-play hand-overs

Prints markdown tables for docs/BENCHMARKS.md. Success share = successful
attempts / attempts, every attempt drawn from the task's own start and goal
distribution. Speed: successful pick-and-place episodes generated per
second of wall-clock generation (resets and episode assembly included),
median of repeats, next to the env's raw steps per second with zero
actions (no contacts, so faster than a generation step) measured in the
same run with the same number of worlds.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from functools import partial
from pathlib import Path

import numpy as np
import yaml
from omegaconf import OmegaConf

from torchrl_demoaug.demos.augment import DemoAugmenter, DemoFollower, augmenter_for
from torchrl_demoaug.demos.behind import pushes_from_behind
from torchrl_demoaug.demos.failures import IN_THE_WAY, NEAR_END, top_block_places
from torchrl_demoaug.demos.format import DemoFormatError
from torchrl_demoaug.demos.noise import DEFAULT_OU_DT, NoiseRanges
from torchrl_demoaug.demos.oculus import import_oculus, load_shipped
from torchrl_demoaug.demos.recordings import SHIPPED_DEMOS
from torchrl_demoaug.demos.tracking import AUTHORS_GRIPPER_GAIN, Tracking
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.tasks import make_task

ROOT = Path(__file__).resolve().parents[1]

AUTHORS_SIGMA, AUTHORS_THETA = (0.0, 0.3), (0.1, 0.5)
NOISE_LEVELS = {
    "none": NoiseRanges((0.0, 0.0), AUTHORS_THETA),
    f"authors' ranges, dt {DEFAULT_OU_DT} (default)": NoiseRanges(AUTHORS_SIGMA, AUTHORS_THETA),
    f"sigma = 0.3 fixed, dt {DEFAULT_OU_DT}": NoiseRanges((0.3, 0.3), AUTHORS_THETA),
    "authors' ranges, dt 0.04 (control period)": NoiseRanges(AUTHORS_SIGMA, AUTHORS_THETA, 0.04),
    "authors' ranges, dt 1 (per-step OU)": NoiseRanges(AUTHORS_SIGMA, AUTHORS_THETA, 1.0),
}
def _share(won: np.ndarray, where: np.ndarray) -> str:
    return f"{won[where].mean():.3f}" if where.any() else "-"


def _note_top_block(in_way: list, won: list, episodes, success: np.ndarray) -> None:
    """stack: per attempt of a batch, whether the top block started in the bottom block's way (within
    IN_THE_WAY of its carry path), on its goal, beside its start (into ``in_way``), and its success
    (into ``won``); demos/failures.py's ``top_block_places``."""
    first = episodes["achieved_goal"][:, 0].numpy().reshape(-1, 2, 3)
    goal = episodes["desired_goal"][:, 0].numpy().reshape(-1, 2, 3)
    places = top_block_places(first, goal)
    in_way.append(np.stack([places > 0, places == 1, places == 2], axis=-1))
    won.append(success)


def _top_block_note(label: str, in_way: list, won: list) -> str:
    """Where the top block started (``_note_top_block``'s attempts) and the success there."""
    (blocked, on_goal, at_start), won = np.concatenate(in_way).T, np.concatenate(won)
    along = blocked & ~on_goal & ~at_start
    return (f"{label}: top block within {IN_THE_WAY} m of the bottom block's carry path in "
            f"{blocked.mean():.1%} of attempts; success {won[blocked].mean():.3f} there, "
            f"{won[~blocked].mean():.3f} elsewhere. Top block within {NEAR_END} m of the bottom block's "
            f"goal: {on_goal.mean():.1%} of attempts, success {_share(won, on_goal)}; of its start: "
            f"{at_start.mean():.1%}, success {_share(won, at_start)}; on the path between: "
            f"{along.mean():.1%}, success {_share(won, along)}")


def success_shares(demos: list[str], attempts: int, num_worlds: int, seed: int, levels: dict = NOISE_LEVELS) -> None:
    print("| demo | noise | attempts | success share | failed attempts by reason (demos/failures.py) |")
    print("|---|---|---|---|---|")
    stack_notes = []
    for name in demos:
        demo = load_shipped(name)
        for level, ranges in levels.items():
            in_way, won = [], []
            note = partial(_note_top_block, in_way, won) if demo.task == "stack" else None
            with augmenter_for(demo, num_worlds=num_worlds, seed=seed, noise=ranges) as augmenter:
                share = augmenter.attempt(attempts, note)
            print(f"| {name} | {level} | {augmenter.attempts} | {share:.3f} | {augmenter.failures.summary() or '-'} |", flush=True)
            if in_way:
                stack_notes.append(_top_block_note(f"stack, {level}", in_way, won))
    print()
    for note in stack_notes:
        print(f"- {note}")
    print()


def tracking_variants(demos: list[str], attempts: int, num_worlds: int, seed: int) -> None:
    """The project's tracking choices against the authors', at the authors' noise ranges (dt as default)."""
    variants = {
        "project (gripper gain 10, delay 2, project z offsets)": (Tracking(), False),
        "authors' gripper gain 0.7": (Tracking(gripper_gain=AUTHORS_GRIPPER_GAIN), False),
        "no gripper delay": (Tracking(gripper_delay=0), False),
        "position gain 20 (not the default)": (Tracking(position_gain=20.0), False),
        "authors' z offsets": (Tracking(), True),
        "all authors' settings": (Tracking(gripper_gain=AUTHORS_GRIPPER_GAIN, gripper_delay=0), True),
    }
    print("| demo | tracking | attempts | success share |")
    print("|---|---|---|---|")
    for name in demos:
        recording = SHIPPED_DEMOS[name]
        for label, (tracking, authors_offset) in variants.items():
            offset = recording.authors_z_offset if authors_offset else recording.z_offset
            if label == "authors' z offsets" and offset == recording.z_offset:
                continue  # the project keeps the authors' offset for this recording
            demo = import_oculus(recording.path, recording.task, recording.style, z_offset=offset)
            with augmenter_for(demo, num_worlds=num_worlds, seed=seed, noise=NoiseRanges(), tracking=tracking) as augmenter:
                share = augmenter.attempt(attempts)
            print(f"| {name} | {label} | {augmenter.attempts} | {share:.3f} |", flush=True)
    print()


# The path options of demos/tracking.py, each row adding one to the row above; the last field names
# the one shipped demo an option acts on (None: all): stack's two on stack, where the other demos
# have no later block and no drag past another block; the steered drag on the drag.
PATH_OPTIONS = (
    ("paper (position gain 10)", {}, None),
    ("position gain 20", {"position_gain": 20.0}, None),
    ("+ clearance 0.07", {"clearance": 0.07}, "stack"),
    ("+ retarget", {"retarget": True}, "stack"),
    ("+ contact radius 0.03", {"contact_radius": 0.03}, None),
    ("+ arrive tolerance 0.005", {"arrive_tolerance": 0.005}, None),
    ("+ steered drag", {"steer_drag": True}, "push_drag"),
)
# Every path option: the default follower (conf/tracking/every_option.yaml), the rows above and the
# steered push, which acts on pushes from behind alone (none of the shipped demos).
ALL_PATH_OPTIONS = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "tracking" / "every_option.yaml"))


def augment_at_paper_settings(demo, options: dict, attempts: int, num_worlds: int, seed: int,
                              each_batch=None, retries: int = 0) -> DemoAugmenter:
    """At least ``attempts`` augmentation attempts of ``demo`` with the tracking ``options`` (and
    ``retries`` per failed draw), at the paper presets' settings (gripper scale 0.3, redrawn solved
    starts, the authors' noise)."""
    with augmenter_for(demo, num_worlds=num_worlds, seed=seed, gripper_action_scale=0.3,
                       noise=NoiseRanges(process="authors"), tracking=Tracking(**options),
                       redraw_solved_starts=True, retries=retries) as augmenter:
        augmenter.attempt(attempts, each_batch)
    return augmenter


def path_options(demos: list[str], attempts: int, num_worlds: int, seed: int) -> None:
    """Success share as the path options are added, at the paper presets' env and noise (gripper
    scale 0.3, redrawn solved starts, the authors' noise process and ranges)."""
    print("| demo | tracking | attempts | success share | failed attempts by reason |")
    print("|---|---|---|---|---|")
    stack_notes = []
    for name in demos:
        demo = load_shipped(name)
        options: dict = {}
        for label, added, only_on in PATH_OPTIONS:
            if only_on not in (None, name):
                continue
            options |= added
            in_way, won = [], []
            note = partial(_note_top_block, in_way, won) if demo.task == "stack" else None
            augmenter = augment_at_paper_settings(demo, options, attempts, num_worlds, seed, note)
            print(f"| {name} | {label} | {augmenter.attempts} | {augmenter.success_share:.3f} | "
                  f"{augmenter.failures.summary() or '-'} |", flush=True)
            if in_way:
                stack_notes.append(_top_block_note(f"stack, {label}", in_way, won))
    print()
    for note in stack_notes:
        print(f"- {note}")
    print()


def retried_draws(demos: list[str], attempts: int, num_worlds: int, seed: int, retries: list[int]) -> None:
    """With every path option, at the paper presets' settings: the share of attempts and of draws of
    starts and goals kept as failed draws are tried again; for stack, what the kept episodes cover:
    the share of them whose top block started in the bottom block's way, against the task's draws."""
    print("| demo | retries | attempts | success share (of attempts) | draws kept (of draws) | "
          "stack: kept episodes with the top block near the carry path / beside the bottom block's start | "
          "failed attempts by reason |")
    print("|---|---|---|---|---|---|---|")
    for name in demos:
        demo = load_shipped(name)
        for r in retries:
            in_way, won = [], []
            note = partial(_note_top_block, in_way, won) if demo.task == "stack" else None
            augmenter = augment_at_paper_settings(demo, ALL_PATH_OPTIONS, attempts, num_worlds, seed, note, r)
            covered = "-"
            if in_way:
                (blocked, _, at_start), kept = np.concatenate(in_way).T, np.concatenate(won)
                covered = (f"{blocked[kept].mean():.1%} / {at_start[kept].mean():.1%} "
                           f"(of all attempts: {blocked.mean():.1%} / {at_start.mean():.1%})")
            print(f"| {name} | {r} | {augmenter.attempts} | {augmenter.success_share:.3f} | "
                  f"{augmenter.draws_solved / augmenter.draws:.3f} ({augmenter.draws_solved} of {augmenter.draws}) | "
                  f"{covered} | {augmenter.failures.summary() or '-'} |", flush=True)
    print()


def tracking_option(variant: str) -> dict:
    """``{"option": value}`` from ``option=value`` (the value read as YAML, as on train.py's command
    line); an option ``Tracking`` does not have is refused."""
    name, sep, value = variant.partition("=")
    if not sep:
        raise SystemExit(f"--with-option {variant!r}: give option=value, e.g. max_action=0.6")
    option = {name: yaml.safe_load(value)}
    try:
        Tracking.from_config(ALL_PATH_OPTIONS | option)
    except ValueError as error:
        raise SystemExit(f"--with-option {variant!r}: {error}") from None
    return option


def recordings(paths: list[str], attempts: int, num_worlds: int, seed: int, retries: tuple[int, ...] = (0,),
               variants: dict[str, dict] | None = None) -> None:
    """Any VR recordings, imported with the importer's defaults as the first task whose cut they
    pass: the success share with the paper's path, the paper's path with the push steered (pushes
    from behind alone) and every path option, at the paper presets' settings, for each number of
    ``retries`` (with retries, the share of draws kept beside it); a recording no task's cut accepts
    is listed with the push cut's refusal. Each of ``variants`` (``"option=value"`` -> its
    ``tracking_option``) is one more column: every path option with that option set."""
    followers = {"paper path": {}, "steered push": {"steer_push": True}, "every path option": ALL_PATH_OPTIONS}
    for variant, option in (variants or {}).items():
        followers[f"every path option, {variant}"] = ALL_PATH_OPTIONS | option
    columns = [f"{label}{'' if r == 0 else f', {r} retries (draws kept)'}" for r in retries for label in followers]
    print(f"| recording | task (style) | {' | '.join(columns)} | failed attempts by reason (every option, last retries) |")
    print("|---|---|" + "---|" * len(columns) + "---|")
    for path in paths:
        demo, refusals = None, []
        for task in ("stack", "pick_and_place", "push"):
            try:
                demo = import_oculus(path, task)
                break
            except DemoFormatError as error:
                refusals.append(str(error).split(": ", 1)[-1])
        name = os.path.basename(path)
        if demo is None:
            print(f"| {name} | refused |{' - |' * len(columns)} push: {refusals[-1]} |", flush=True)
            continue
        cells = []
        for r in retries:
            for label, options in followers.items():
                if label == "steered push" and not pushes_from_behind(demo):
                    cells.append("-")
                    continue
                augmenter = augment_at_paper_settings(demo, options, attempts, num_worlds, seed, retries=r)
                kept = f" ({augmenter.draws_solved / augmenter.draws:.3f})" if r else ""
                cells.append(f"{augmenter.success_share:.3f}{kept}")
                if label == "every path option":
                    every_option = augmenter  # the reasons column is its, at the last retries
        style = f" ({demo.source['style']})" if demo.source.get("style") else ""
        print(f"| {name} | {demo.task}{style} | {' | '.join(cells)} | {every_option.failures.summary() or '-'} |", flush=True)
    print()


def handovers(demos: list[str], attempts: int, seed: int, steps: list[int], position_gains: list[float]) -> None:
    """Pre-play's hand-over: the follower drives the first n steps of an episode, then the arm holds
    still (zero actions) to the end; success at the end, in the training env (the paper presets'
    gripper action scale and redrawn starts). What a reverse curriculum's first floor gives for free."""
    print("| demo | position gain | " + " | ".join(f"hand-over at step {n}" for n in steps) + " |")
    print("|---|---|" + "---|" * len(steps))
    for name in demos:
        demo = load_shipped(name)
        for gain in position_gains:
            shares = []
            for n in steps:
                sim = TaskSimulation(make_task(demo.task, redraw_solved_starts=True), attempts, seed,
                                     gripper_action_scale=0.3)
                observation = sim.reset()
                follower = DemoFollower(demo, attempts, sim.task.max_episode_steps, NoiseRanges(),
                                        np.random.default_rng(seed), Tracking(position_gain=gain))
                n_objects = demo.object_starts.shape[0]
                follower.reset(None, observation.achieved_goal.reshape(attempts, n_objects, 3).astype(np.float64),
                               observation.desired_goal.reshape(attempts, n_objects, 3).astype(np.float64))
                for t in range(sim.task.max_episode_steps):
                    scripted = follower.act(observation.observation, sim.elapsed_steps)
                    result = sim.step((scripted if t < n else np.zeros_like(scripted)).astype(np.float32))
                    observation = result.obs
                solved = sim.task.is_success(observation.achieved_goal, observation.desired_goal)
                shares.append(f"{np.mean(solved):.3f}")
                sim.close()
            print(f"| {name} | {gain:g} | " + " | ".join(shares) + " |", flush=True)
    print()


def env_steps_per_second(task: str, num_worlds: int, steps: int = 200) -> float:
    sim = TaskSimulation(make_task(task), num_worlds=num_worlds, seed=0)
    sim.reset()
    zeros = np.zeros((num_worlds, sim.action_dim))
    start = time.perf_counter()
    for _ in range(steps):
        sim.step(zeros)
    elapsed = time.perf_counter() - start
    sim.close()
    return steps * num_worlds / elapsed


def speed(worlds: list[int], n_success: int, repeats: int, seed: int) -> None:
    """Successful episodes generated per second (every success found counts, also those past ``n_success``)."""
    demo = load_shipped("pick_and_place")
    print(
        "| num_worlds | successful episodes/s (median) | attempts/s | generation env steps/s | "
        "raw env steps/s (zero actions) | runs |"
    )
    print("|---|---|---|---|---|---|")
    for n in worlds:
        rates, attempt_rates, raw = [], [], []
        for r in range(repeats):
            with augmenter_for(demo, num_worlds=n, seed=seed + r, noise=NoiseRanges()) as augmenter:
                start = time.perf_counter()
                augmenter.collect(n_success)
                elapsed = time.perf_counter() - start
            rates.append(augmenter.successes / elapsed)
            attempt_rates.append(augmenter.attempts / elapsed)
            raw.append(env_steps_per_second("pick_and_place", n))
        steps = make_task("pick_and_place").max_episode_steps
        print(
            f"| {n} | {statistics.median(rates):.1f} | {statistics.median(attempt_rates):.1f} | "
            f"{statistics.median(attempt_rates) * steps:.0f} | {statistics.median(raw):.0f} | {repeats} x {n_success} |",
            flush=True,
        )
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--attempts", type=int, default=256, help="attempts per demo and noise level")
    parser.add_argument("--num-worlds", type=int, default=64)
    parser.add_argument("--speed-worlds", type=int, nargs="+", default=[32, 64])
    parser.add_argument("--speed-episodes", type=int, default=240, help="successful episodes per speed run")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--demos", nargs="+", choices=list(SHIPPED_DEMOS), default=list(SHIPPED_DEMOS),
                        help="shipped demos whose shares to measure (default: all)")
    parser.add_argument("--skip-shares", action="store_true")
    parser.add_argument("--default-noise-only", action="store_true", help="success shares at the default noise only")
    parser.add_argument("--skip-speed", action="store_true")
    parser.add_argument("--tracking", action="store_true", help="also compare the tracking choices with the authors'")
    parser.add_argument("--path-options", action="store_true",
                        help="also the success share as each path option is added, at the paper presets' settings")
    parser.add_argument("--retries", type=int, nargs="+", default=[], metavar="K",
                        help="also, with every path option, the attempts and draws kept at each number of retries "
                        "(with --recordings: their columns at each number, and --skip-retries for them alone)")
    parser.add_argument("--skip-retries", action="store_true", help="with --retries: not the shipped demos' table")
    parser.add_argument("--recordings", nargs="+", default=[], metavar="TXT",
                        help="also VR recordings of your own: their success shares with the paper's path and every option")
    parser.add_argument("--with-option", nargs="+", default=[], metavar="OPTION=VALUE",
                        help="with --recordings: one more column each, every path option with this tracking option set")
    parser.add_argument("--handover", action="store_true",
                        help="also success when pre-play hands over at --handover-steps to an arm that holds still")
    parser.add_argument("--handover-steps", type=int, nargs="+", default=[40, 60, 70, 80, 90, 100])
    parser.add_argument("--handover-gains", type=float, nargs="+", default=[10.0, 20.0])
    args = parser.parse_args()
    variants = {variant: tracking_option(variant) for variant in args.with_option}  # a bad one fails before any measurement
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs\n")
    if not args.skip_shares:
        default = next(level for level in NOISE_LEVELS if "(default)" in level)
        levels = {default: NOISE_LEVELS[default]} if args.default_noise_only else NOISE_LEVELS
        success_shares(args.demos, args.attempts, args.num_worlds, args.seed, levels)
    if args.tracking:
        tracking_variants(args.demos, args.attempts, args.num_worlds, args.seed)
    if args.path_options:
        path_options(args.demos, args.attempts, args.num_worlds, args.seed)
    if args.retries and not args.skip_retries:
        retried_draws(args.demos, args.attempts, args.num_worlds, args.seed, args.retries)
    if args.recordings:
        recordings(args.recordings, args.attempts, args.num_worlds, args.seed, tuple(args.retries or [0]),
                   variants)
    if args.handover:
        handovers(args.demos, args.attempts, args.seed, args.handover_steps, args.handover_gains)
    if not args.skip_speed:
        speed(args.speed_worlds, args.speed_episodes, args.repeats, args.seed)


if __name__ == "__main__":
    main()
