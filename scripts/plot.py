"""Paper-style learning curves from training logs: mean success with a one-std band across seeds.

    python scripts/plot.py runs/results/push --out docs/figures/push.png

Every ``metrics.csv`` below the given directories is one seed of the
experiment named in its run's ``train_config.yaml`` (a training run
directory, or its record under results/; records filed as "cut" by
scripts/results.py are left out unless ``--include-cut``). Also prints, per
experiment, the first epoch at which the mean evaluation success reaches
the threshold, with the env steps and wall clock it took, and per seed when
it first reached each of ``--per-seed`` thresholds, and, for records whose final
policy was scored (``evaluate.py --save``), that score beside the run's cost.

``--reference CSV`` adds another code's curve (an ``epoch`` column and one
column of success per seed, as in docs/reference/), on the episode or
env-step axis, drawn dashed as far as the runs go.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from omegaconf import OmegaConf

from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.learner.evaluation import TRANSFER_FILE
from torchrl_demoaug.learner.metrics import read_metrics

SHARE_COLUMNS = ("eval_success", "train_success")


def experiment_name(cfg) -> str:
    # Runs made before experiments carried a name: label them as the presets do.
    if OmegaConf.select(cfg, "name") is not None:
        return str(cfg.name)
    if cfg.demo.source == "none":
        return f"{cfg.env.task}_baseline"
    return f"{cfg.env.task}_{cfg.demo.source}_{OmegaConf.select(cfg, 'demo.name', default=cfg.env.task)}"


def is_cut(run_dir: Path) -> bool:
    provenance = run_dir / "provenance.json"
    return provenance.is_file() and json.loads(provenance.read_text()).get("status") == "cut"


def load_runs(roots: list[Path], include_cut: bool = False) -> dict[str, list[dict[str, np.ndarray]]]:
    """``{experiment name: [one dict of columns per seed]}``."""
    runs = defaultdict(list)
    for root in roots:
        for path in sorted(root.rglob("metrics.csv")):
            if not include_cut and is_cut(path.parent):
                print(f"left out (cut): {path.parent}")
                continue
            try:
                rows = read_metrics(path)
                cfg = OmegaConf.load(path.parent / "train_config.yaml")
            except (ValueError, OSError) as error:  # one bad record does not hide every figure of its tree
                print(f"left out (unreadable): {error}")
                continue
            if rows:
                columns = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
                for key in SHARE_COLUMNS:
                    # Older runs logged float32 means (36 of 40 as 0.89999998): read them as the shares they are.
                    columns[key] = np.round(columns[key], 6)
                columns["record"] = path.parent  # where final_policies reads evaluation.json and provenance.json
                runs[experiment_name(cfg)].append(columns)
    if not runs:
        raise SystemExit(f"no metrics.csv under {', '.join(map(str, roots))}")
    return runs


def summarize(runs, threshold: float) -> list[str]:
    lines = [
        (f"| experiment | seeds | epochs | final success (mean ± std) | first epoch mean >= {threshold:.0%} "
         "| env steps then | wall clock then (s, mean) |"),
        "|---|---|---|---|---|---|---|",
    ]
    for name, seeds in sorted(runs.items()):
        n = min(len(s["epoch"]) for s in seeds)
        success = np.stack([s["eval_success"][:n] for s in seeds])
        mean = success.mean(0)
        reached = np.flatnonzero(mean >= threshold)
        if len(reached):
            k = reached[0]
            steps = int(np.mean([s["env_steps"][k] for s in seeds]))
            clock = np.mean([s["wall_clock_s"][k] for s in seeds])
            first = f"{k} | {steps:,} | {clock:,.0f}"
        else:
            first = "not reached | - | -"
        lines.append(f"| {name} | {len(seeds)} | {n} | {mean[-1]:.2f} ± {success[:, -1].std():.2f} | {first} |")
    return lines


def per_seed_thresholds(runs, thresholds: list[float]) -> list[str]:
    """Per experiment and threshold: episodes, env steps and wall clock at each seed's first evaluation
    at or above it (mean ± std over the seeds that got there, and how many did)."""
    lines = ["| experiment | threshold | seeds reached | episodes | env steps | wall clock (s) |", "|---|---|---|---|---|---|"]
    for name, seeds in sorted(runs.items()):
        for threshold in thresholds:
            firsts = [np.flatnonzero(s["eval_success"] >= threshold) for s in seeds]
            hits = [(s, f[0]) for s, f in zip(seeds, firsts) if len(f)]
            cells = ["-", "-", "-"]
            if hits:
                cells = [
                    f"{np.mean(v):,.0f} ± {np.std(v):,.0f}"
                    for v in ([s[key][k] for s, k in hits] for key in ("episodes", "env_steps", "wall_clock_s"))
                ]
            lines.append(f"| {name} | {threshold:.2f} | {len(hits)} of {len(seeds)} | {' | '.join(cells)} |")
    return lines


def final_policies(runs) -> list[str]:
    """Per seed whose record holds ``evaluation.json`` (``evaluate.py --save``): how its run ended,
    its cost (env steps; minutes of training and of making the demo buffer, and the machine's
    highest load while it trained: about the run's own threads when it was alone) and its final
    policy's success over the evaluation's episodes."""
    lines = ["| experiment | seed | env steps | training (min) | demo buffer (min) | max load | final policy: success (episodes) | ended |",
             "|---|---|---|---|---|---|---|---|"]
    for name, seeds in sorted(runs.items()):
        for columns in seeds:
            record = columns["record"]
            if not (record / "evaluation.json").is_file():
                continue
            evaluation = json.loads((record / "evaluation.json").read_text())
            provenance = json.loads((record / "provenance.json").read_text())
            first, *_ = provenance["segments"]
            setup = f"{first['setup_s'] / 60:.1f}" if first.get("setup_s") is not None else "-"
            loads = [segment.get("max_load_average") for segment in provenance["segments"]]
            load = f"{max(loads):.1f}" if None not in loads else "-"
            seed = OmegaConf.load(record / "train_config.yaml").seed
            lines.append(f"| {name} | {seed} | {int(columns['env_steps'][-1]):,} | {columns['wall_clock_s'][-1] / 60:.1f} "
                         f"| {setup} | {load} | {evaluation['success']:.3f} ({evaluation['episodes']}) "
                         f"| {provenance.get('stop_reason') or provenance['status']} |")
    return lines if len(lines) > 2 else []


def transfer_table(runs) -> list[str]:
    """Per seed whose record holds ``transfer.json`` (``evaluate.py --sim panda-gym twin --save``): its final
    policy's success in this project's sim and zero-shot in panda-gym's task and on the hardware's MuJoCo twin
    (by its physics; its steps shortened or stretched by the speed cap), over the same count of episodes; "-" for
    a sim it was not scored in."""
    header = ("| experiment | seed | episodes | this project's sim (MuJoCo) | panda-gym (PyBullet) | hardware twin "
              "| hardware twin, stretched steps |")
    lines = [header, "|---|---|---|---|---|---|---|"]
    for name, seeds in sorted(runs.items()):
        for columns in seeds:
            path = columns["record"] / TRANSFER_FILE
            if path.is_file():
                transfer = json.loads(path.read_text())
                seed = OmegaConf.load(columns["record"] / "train_config.yaml").seed
                scores = " | ".join(f"{transfer[key]:.3f}" if key in transfer else "-"
                                    for key in ("own", "panda_gym", "twin", "twin_stretched"))
                lines.append(f"| {name} | {seed} | {transfer['episodes']} | {scores} |")
    return lines if len(lines) > 2 else []


EPISODE_STEPS = 50  # push and pick-and-place, in both codes


def load_reference(path: Path, episodes_per_epoch: int) -> dict[str, np.ndarray]:
    """Columns like a run's: the seed mean of the reference's success after each of its epochs."""
    with path.open() as f:
        rows = list(csv.DictReader(f))
    seeds = [k for k in rows[0] if k != "epoch"] if rows else []
    if not seeds or "epoch" not in rows[0]:
        raise SystemExit(f"{path}: a reference needs an 'epoch' column and one success column per seed")
    try:
        epoch = np.array([float(r["epoch"]) for r in rows])
        success = np.array([[float(r[k]) for k in seeds] for r in rows])
    except ValueError as error:
        raise SystemExit(f"{path}: not a number in the reference ({error})")
    episodes = (epoch + 1) * episodes_per_epoch
    return {"episodes": episodes, "env_steps": episodes * EPISODE_STEPS, "mean": success.mean(1),
            "std": success.std(1), "seeds": len(seeds)}


def first_reaching(reference: dict[str, np.ndarray], threshold: float) -> str:
    reached = np.flatnonzero(reference["mean"] >= threshold)
    return f"{int(reference['episodes'][reached[0]]):,} episodes" if len(reached) else "not reached"


X_LABELS = {"epoch": "epoch", "episodes": "episodes", "env_steps": "env steps", "wall_clock_s": "wall clock (s)"}
Y_LABELS = {
    "eval_success": "success rate (deterministic policy)",
    "train_success": "success rate (training episodes, with exploration)",
}


def draw_mean_and_band(ax, x, mean, std, label: str, line: str = "-", color=None, alpha: float = 0.2) -> None:
    """The seed mean, and a one-std band clipped to the [0, 1] a success rate lives in."""
    drawn = ax.plot(x, mean, line, color=color, label=label)[0]
    ax.fill_between(x, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), color=drawn.get_color(), alpha=alpha)


CURVE_COLORS = plt.get_cmap("tab10").colors
CURVE_LINES = ("-", "-.", ":")  # "--" is the reference's


def curve_style(index: int) -> tuple[str, tuple]:
    """(line, colour) of the index-th curve: the ten colours, then again with another line, so no two curves look alike."""
    return CURVE_LINES[index // len(CURVE_COLORS) % len(CURVE_LINES)], CURVE_COLORS[index % len(CURVE_COLORS)]


def seed_count(n: int) -> str:
    return f"{n} seed" if n == 1 else f"{n} seeds"


def plot(runs, x_key: str, y_key: str, out: Path, title: str, reference=None, reference_label: str = "",
         log_x: bool = False):
    """Draw the curves, save them to `out`, and return the figure."""
    fig, ax = plt.subplots(figsize=(6, 4))
    x_end = 0.0
    for index, (name, seeds) in enumerate(sorted(runs.items())):
        n = min(len(s["epoch"]) for s in seeds)
        x = np.mean([s[x_key][:n] for s in seeds], axis=0)
        x_end = max(x_end, x[-1])
        success = np.stack([s[y_key][:n] for s in seeds])
        draw_mean_and_band(ax, x, success.mean(0), success.std(0), f"{name} ({seed_count(len(seeds))})",
                           *curve_style(index))
    if reference is not None:
        # Up to the first reference point past the runs' end, so the line reaches the edge.
        n = int(np.searchsorted(reference[x_key], x_end)) + 1
        draw_mean_and_band(ax, reference[x_key][:n], reference["mean"][:n], reference["std"][:n],
                           f"{reference_label} ({seed_count(reference['seeds'])})", line="--", color="k", alpha=0.1)
        ax.set_xlim(right=x_end)
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(X_LABELS[x_key])
    ax.set_ylabel(Y_LABELS[y_key])
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    # Learning curves rise to the right: keep the top left free, or, on a log axis where the
    # fast runs end top left, the bottom right.
    ax.legend(loc="lower right" if log_x else "upper left", fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    return fig


@one_line_errors
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("roots", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=Path("learning_curves.png"))
    parser.add_argument("--x", dest="x_key", choices=list(X_LABELS), default="epoch",
                        help="wall_clock_s: each run's own training time (on a shared machine, as its provenance says)")
    parser.add_argument("--y", dest="y_key", choices=list(Y_LABELS), default="eval_success",
                        help="curve to draw; the printed table is always the deterministic evaluation")
    parser.add_argument("--threshold", type=float, default=0.8)
    parser.add_argument("--title", default="")
    parser.add_argument("--reference", type=Path, help="another code's success per epoch, one column per seed")
    parser.add_argument("--reference-episodes-per-epoch", type=int, default=1280,
                        help="its epoch size (the paper code's: 20 cycles x 16 episodes x 4 workers)")
    parser.add_argument("--reference-label", default="paper code")
    parser.add_argument("--per-seed", type=float, nargs="*", default=[0.5, 0.8], metavar="T",
                        help="thresholds for the per-seed table")
    parser.add_argument("--include-cut", action="store_true", help="also draw records filed as cut")
    parser.add_argument("--log-x", action="store_true", help="a logarithmic x axis (runs whose budgets differ tenfold)")
    args = parser.parse_args()
    reference = None
    if args.reference is not None:
        if args.x_key not in ("episodes", "env_steps"):
            parser.error("--reference needs --x episodes or --x env_steps: the two codes' epochs differ in size, "
                         "and the reference has no wall clock of this machine")
        if args.y_key != "eval_success":
            parser.error("--reference is another code's evaluation success: draw it with --y eval_success")
        if not args.reference.is_file():
            parser.error(f"--reference {args.reference}: no such file")
        reference = load_reference(args.reference, args.reference_episodes_per_epoch)
    runs = load_runs(args.roots, args.include_cut)
    plot(runs, args.x_key, args.y_key, args.out, args.title, reference, args.reference_label, args.log_x)
    print("\n".join(summarize(runs, args.threshold)))
    if args.per_seed:
        print()
        print("\n".join(per_seed_thresholds(runs, args.per_seed)))
    for table in (final_policies(runs), transfer_table(runs)):
        if table:
            print()
            print("\n".join(table))
    if reference is not None:
        print(f"\n{args.reference_label}: seed mean first >= {args.threshold:.0%} after "
              f"{first_reaching(reference, args.threshold)}")
    print(f"\nfigure: {args.out}")


if __name__ == "__main__":
    main()
