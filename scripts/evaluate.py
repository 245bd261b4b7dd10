"""Success rate of a trained policy over N episodes, and a video.

    python scripts/evaluate.py runs/push/<run> --episodes 100 --video runs/push/<run>/eval.mp4

Loads the run's last checkpoint (networks and normaliser) and its config,
runs the deterministic policy in fresh episodes (a seed apart from training's)
and prints the share that end in success (for stack also each block's share at its goal).

Robustness: ``--perturb`` evaluates it over a grid of perturbed physics and
sensing (learner/robustness.py): rows nominal, each randomised factor alone and
all combined; one column per perturbation (a preset of sim/randomization.py or
a JSON mapping of ranges). It prints the table and writes a heat map:

    python scripts/evaluate.py runs/push/<run> --perturb light paper_hardware \
        'late={"action_latency": [2, 2]}' --figure robustness.png

Pre-play: ``--handover 10`` pre-plays every episode for n ~ U{0..T-1} steps and
prints the policy's success by where it took over, in bands of 10 steps (where a
reverse curriculum, ``preplay.curriculum``, stands).

Why: ``--why`` also counts the failed episodes by reason (demos/failures.py: a block never
moved, dropped, the other block hit before the run's demonstration turns to it, the goal missed).

Transfer: ``--sim panda-gym`` also runs the policy in panda-gym's PyBullet task of the
same name, zero-shot, the observation and action mapped as envs/panda_gym_transfer.py
says, twice for a task whose fingers move there: from panda-gym's own start (fingers closed) and
from the project's (fingers open, ``panda_gym_open_start``); ``--sim twin`` on the MuJoCo twin of the hardware env at the hardware's settings
(hardware/twin_transfer.py: wrist-camera images through the AprilTag tracker, the 0.25 m/s
speed cap), scored by the twin's physics, with the perception's verdict beside it;
capped steps shortened to one control period; ``--sim twin-stretched`` the same with a capped
step taking the control periods it needs, as the hardware env steps by default
(``HardwareEnvConfig.capped_steps``); ``--sim panda-gym twin-stretched`` both. ``--save`` writes the scores to ``transfer.json`` (results.py files it),
merged into one of the same checkpoint, seed and episode count that the other ``--sim`` wrote:

    python scripts/evaluate.py runs/pick_and_place/<run> --episodes 100 --sim panda-gym twin-stretched --save

Exploration: ``--explore SIGMA SHARE`` scores the policy with Gaussian noise of
SIGMA on its actions and SHARE of them uniformly random (the paper's 0.2 0.3):
how often its own training episodes can succeed. With ``--handover`` also by step:

    python scripts/evaluate.py runs/stack/<run> --handover 20 --explore 0.2 0.3
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from omegaconf import OmegaConf

from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.learner.checkpoint import load_run_policy
from torchrl_demoaug.learner.evaluation import EVALUATION_FILE, evaluate_blocks, record_video, save_transfer
from torchrl_demoaug.learner.factories import clock_of, make_panda_env


@one_line_errors
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=123)
    parser.add_argument("--video", type=Path, default=None, help="write an mp4 of one episode here")
    parser.add_argument("--save", action="store_true",
                        help="write the result to <run_dir>/evaluation.json (results.py files it with the record)")
    parser.add_argument("--why", action="store_true",
                        help="also say why each failed episode failed (block never moved, dropped, the other block hit, ...)")
    parser.add_argument("--sim", nargs="+", choices=["own", "panda-gym", "twin", "twin-stretched"], default=["own"],
                        help="panda-gym: also in panda-gym's PyBullet task of the same name, zero-shot (the transfer "
                        "extra); twin: also on the MuJoCo twin of the hardware env at the hardware's settings (perception "
                        "in the loop, the 0.25 m/s speed cap; about 5 s an episode on one core), a capped step "
                        "shortened to one period; twin-stretched: the same with the cap stretching a step over the "
                        "periods it needs, as the hardware env does by default (capped_steps=stretched); with --save, the scores go to "
                        "<run_dir>/transfer.json")
    parser.add_argument("--twin-max-frames-unseen", type=int, default=None, metavar="K",
                        help="with --sim twin: end an episode when a block is unseen for more than K frames, as the "
                        "hardware does (its default 10); default: never, since the wrist camera cannot see a block "
                        "under or between the fingers and the stop would score the camera's mount, not the policy")
    parser.add_argument("--perturb", nargs="+", default=None, metavar="SPEC",
                        help="robustness grid columns: presets (light, paper_hardware) or JSON mappings of ranges, "
                        "optionally named NAME=SPEC")
    parser.add_argument("--handover", type=int, default=None, metavar="WIDTH",
                        help="pre-play every episode (n ~ U{0..T-1}) and print success by hand-over step, in bands of WIDTH")
    parser.add_argument("--explore", nargs=2, type=float, default=None, metavar=("SIGMA", "SHARE"),
                        help="act with exploration noise (Gaussian SIGMA, SHARE of uniformly random actions), "
                        "as in training; not with --perturb")
    parser.add_argument("--figure", type=Path, default=None,
                        help="heat map of the --perturb grid (default: <run_dir>/robustness.png)")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes {args.episodes}: evaluate at least one episode")
    if not args.run_dir.is_dir():
        parser.error(f"{args.run_dir}: no such run directory")
    elsewhere = [sim for sim in args.sim if sim != "own"]
    if elsewhere and (args.perturb or args.handover or args.explore):
        parser.error(f"--sim {' '.join(elsewhere)} scores the deterministic policy alone: "
                     "not with --perturb, --handover or --explore")
    if args.twin_max_frames_unseen is not None and not {"twin", "twin-stretched"} & set(args.sim):
        parser.error("--twin-max-frames-unseen is a setting of the twin: give --sim twin")
    if args.twin_max_frames_unseen is not None and args.twin_max_frames_unseen < 0:
        parser.error(f"--twin-max-frames-unseen {args.twin_max_frames_unseen}: a count of frames, >= 0")
    if args.explore and args.perturb:
        parser.error("--explore scores the training behaviour; the robustness grid (--perturb) is of the deterministic policy")
    exploration = explore(args)
    if args.perturb:
        robustness(args)
        return
    if args.handover:
        handover(args, exploration)
        return

    policy, cfg, epoch = load_run_policy(args.run_dir)
    cfg = OmegaConf.create(cfg)
    # The env as the run trained in it (its gripper action scale and start draws).
    env = make_panda_env(cfg, args.episodes, args.seed)
    success, blocks = evaluate_blocks(env, policy, exploration)
    print(f"{cfg.env.task}: success {success:.3f} over {args.episodes} episodes{described(args)} (checkpoint of epoch {epoch})")
    if len(blocks) > 1:  # which part of a multi-block task fails
        names = ", ".join(f"{spec.name} {share:.3f}" for spec, share in zip(env.task.targets, blocks, strict=True))
        print(f"each block within {env.task.distance_threshold * 100:g} cm of its goal at the end: {names}")
    if args.why:
        why(args, policy, cfg)
    if elsewhere:
        transfer(args, policy, cfg, epoch, success, env.task)
    elif args.save:
        result = {"episodes": args.episodes, "success": success, "seed": args.seed, "epoch": epoch,
                  "blocks": {spec.name: share for spec, share in zip(env.task.targets, blocks, strict=True)}}
        path = args.run_dir / EVALUATION_FILE
        path.write_text(json.dumps(result, indent=2) + "\n")
        print("saved:", path)
    if args.video:
        print("video:", record_video(make_panda_env(cfg, 1, args.seed), policy, args.video))
    env.close()


def why(args, policy, cfg) -> None:
    """The failed episodes by reason, on the same starts (a rollout of its own)."""
    from torchrl_demoaug.demos.augment import first_step_of_each_block
    from torchrl_demoaug.demos.tracking import Tracking
    from torchrl_demoaug.learner.demo_sources import load_demonstration
    from torchrl_demoaug.learner.evaluation import evaluate_with_reasons

    env = make_panda_env(cfg, args.episodes, args.seed)
    recording = cfg.demo.get("name") if cfg.demo.source == "human" else None
    path_share = Tracking.from_config(cfg.demo.get("tracking")).path_share
    schedule = (first_step_of_each_block(load_demonstration(recording, cfg.env.task), env.task.max_episode_steps, path_share)
                if recording else None)
    _, report, by_place = evaluate_with_reasons(env, policy, schedule)
    print(f"failed episodes by reason: {report.summary() or 'none'}")
    if by_place:
        print(f"success by where the top block started (episodes): {by_place}")
    env.close()


def transfer(args, policy, cfg, epoch: int, own: float, task) -> None:
    """The policy zero-shot in each of ``--sim``'s other sims, beside its score here; saved with ``--save``."""
    scale = cfg.env.gripper_action_scale  # the other sims' gripper acts as the run's did in training
    rows = [("this project's (MuJoCo)", f"{own:.3f}", "")]
    result = {"episodes": args.episodes, "seed": args.seed, "epoch": epoch, "own": own}
    if "panda-gym" in args.sim:
        from torchrl_demoaug.envs.panda_gym_transfer import BLOCKED_GRIPPER, PANDA_GYM_IDS, panda_gym_success

        name = f"panda-gym {PANDA_GYM_IDS[task.name]} (PyBullet)"
        result["panda_gym"] = panda_gym_success(policy, task, args.episodes, args.seed, scale, clock_of(cfg))
        rows.append((f"{name}, its own start (fingers closed)", f"{result['panda_gym']:.3f}", ""))
        if task.name not in BLOCKED_GRIPPER:  # blocked fingers stay closed: one start only
            result["panda_gym_open_start"] = panda_gym_success(policy, task, args.episodes, args.seed, scale,
                                                               clock_of(cfg), open_start=True)
            rows.append((f"{name}, the project's start (fingers open)", f"{result['panda_gym_open_start']:.3f}", ""))
    for sim, capped_steps in (("twin", "shortened"), ("twin-stretched", "stretched")):
        if sim not in args.sim:
            continue
        from torchrl_demoaug.hardware.twin_transfer import twin_success

        twin = twin_success(policy, task, args.episodes, args.seed, scale, args.twin_max_frames_unseen, capped_steps,
                            clock_of(cfg))
        result[sim.replace("-", "_")] = twin.physics
        rows.append((f"the hardware's MuJoCo twin (wrist camera + tags, 0.25 m/s cap, {capped_steps} steps)",
                     f"{twin.physics:.3f} by its physics", f"{twin.perceived:.3f}"))
        limit = args.twin_max_frames_unseen
        unseen = "never" if limit is None else f"after more than {limit} frames"
        print(f"{sim} episodes (a block unseen ends one: {unseen}) ended by: "
              + ", ".join(f"{reason} ({count})" for reason, count in twin.stop_reasons.items()))
    print("\n| sim | episodes | success | by the perception |\n|---|---|---|---|")
    for sim, success, perceived in rows:
        print(f"| {sim} | {args.episodes} | {success} | {perceived} |")
    if args.save:
        path, replaced = save_transfer(args.run_dir, result)
        if replaced:
            print(replaced)
        print("saved:", path)


def explore(args):
    """The exploration module of ``--explore``, seeded apart from the env's draws; None without it."""
    if not args.explore:
        return None
    import torch

    from torchrl_demoaug.learner.exploration import GaussianAndRandomActions

    torch.manual_seed(args.seed)  # the module draws from torch's global generator, as in training
    return GaussianAndRandomActions(*args.explore)


def described(args) -> str:
    return f" with exploration sigma {args.explore[0]:g}, random share {args.explore[1]:g}" if args.explore else ""


def handover(args, exploration) -> None:
    from torchrl_demoaug.learner.evaluation import success_by_handover
    from torchrl_demoaug.learner.factories import make_train_env

    policy, cfg, epoch = load_run_policy(args.run_dir)
    cfg = OmegaConf.create(cfg)
    if not cfg.preplay.enabled:
        raise SystemExit(f"{args.run_dir} trained without pre-play: --handover needs a pre-play run")
    env = make_train_env(cfg, args.episodes)
    env.set_seed(args.seed)
    env.transform.share = 1.0  # every episode pre-played, n ~ U{0..T-1}
    print(f"{cfg.env.task}: success by pre-play hand-over step, {args.episodes} episodes{described(args)} "
          f"(checkpoint of epoch {epoch})\n")
    print("| hand-over at steps | episodes | success |\n|---|---|---|")
    for first, end, count, share in success_by_handover(env, policy, args.handover, exploration):
        print(f"| {first}-{end - 1} | {count} | {share:.2f} |")
    env.close()


def robustness(args) -> None:
    from torchrl_demoaug.learner.evaluation import evaluate as success_in
    from torchrl_demoaug.learner.robustness import evaluate_grid, heat_map, markdown_table, parse_perturbation

    columns = dict(parse_perturbation(spec, k) for k, spec in enumerate(args.perturb))  # a bad spec fails before any work
    policy, cfg, epoch = load_run_policy(args.run_dir)
    cfg = OmegaConf.create(cfg)

    def success_of(randomization) -> float:
        env = make_panda_env(cfg, args.episodes, args.seed, randomization=randomization)
        try:
            return success_in(env, policy)
        finally:
            env.close()

    rows, table = evaluate_grid(columns, success_of)
    print(f"{cfg.env.task}: success over {args.episodes} episodes (seed {args.seed}, checkpoint of epoch {epoch})\n")
    print(markdown_table(rows, list(columns), table))
    figure = heat_map(rows, list(columns), table, args.figure or args.run_dir / "robustness.png",
                      title=f"{cfg.env.task}: success under perturbation")
    print("\nheat map:", figure)


if __name__ == "__main__":
    main()
