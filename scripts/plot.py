"""Paper-style learning curves from training logs: mean success with a one-std band across seeds.

    python scripts/plot.py runs/results/push --out docs/figures/push.png

Every ``metrics.csv`` below the given directories is one seed of the
experiment named in its run's ``train_config.yaml``. Also prints, per
experiment, the first epoch at which the mean evaluation success reaches
the threshold, with the env steps and wall clock it took.
"""

from __future__ import annotations

import argparse
import csv
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402


def experiment_name(cfg) -> str:
    # Runs made before experiments carried a name: label them as the presets do.
    default = f"{cfg.env.task}_baseline" if cfg.demo.source == "none" else f"{cfg.env.task}_{cfg.demo.source}_{cfg.demo.name}"
    return str(OmegaConf.select(cfg, "name", default=default))


def load_runs(roots: list[Path]) -> dict[str, list[dict[str, np.ndarray]]]:
    """``{experiment name: [one dict of columns per seed]}``."""
    runs = defaultdict(list)
    for root in roots:
        for path in sorted(root.rglob("metrics.csv")):
            cfg = OmegaConf.load(path.parent / "train_config.yaml")
            with path.open() as f:
                rows = list(csv.DictReader(f))
            if rows:
                runs[experiment_name(cfg)].append({k: np.array([float(r[k]) for r in rows]) for k in rows[0]})
    if not runs:
        raise SystemExit(f"no metrics.csv under {', '.join(map(str, roots))}")
    return runs


def summarize(runs, threshold: float) -> list[str]:
    lines = [
        f"| experiment | seeds | epochs | final success (mean ± std) | first epoch mean >= {threshold:.0%} "
        f"| env steps then | wall clock then (s, mean) |",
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


Y_LABELS = {
    "eval_success": "success rate (deterministic policy)",
    "train_success": "success rate (training episodes, with exploration)",
}


def plot(runs, x_key: str, y_key: str, out: Path, title: str) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, seeds in sorted(runs.items()):
        n = min(len(s["epoch"]) for s in seeds)
        x = np.mean([s[x_key][:n] for s in seeds], axis=0)
        success = np.stack([s[y_key][:n] for s in seeds])
        mean, std = success.mean(0), success.std(0)
        ax.plot(x, mean, label=f"{name} ({len(seeds)} seeds)")
        ax.fill_between(x, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), alpha=0.2)
    ax.set_xlabel({"epoch": "epoch", "episodes": "episodes", "env_steps": "env steps"}[x_key])
    ax.set_ylabel(Y_LABELS[y_key])
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("roots", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=Path("learning_curves.png"))
    parser.add_argument("--x", dest="x_key", choices=["epoch", "episodes", "env_steps"], default="epoch")
    parser.add_argument("--y", dest="y_key", choices=list(Y_LABELS), default="eval_success",
                        help="curve to draw; the printed table is always the deterministic evaluation")
    parser.add_argument("--threshold", type=float, default=0.8)
    parser.add_argument("--title", default="")
    args = parser.parse_args()
    runs = load_runs(args.roots)
    plot(runs, args.x_key, args.y_key, args.out, args.title)
    print("\n".join(summarize(runs, args.threshold)))
    print(f"\nfigure: {args.out}")


if __name__ == "__main__":
    main()
