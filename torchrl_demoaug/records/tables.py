"""The markdown tables printed beside the learning curves, from records as ``reading.load_runs``
gives them: the first epoch the seed mean reaches a threshold, each seed's first evaluation at or
above thresholds, the final policies' scores beside their runs' cost, the zero-shot transfer
scores, and where another code's curve first reaches a threshold.
"""

from __future__ import annotations

import json

import numpy as np
from omegaconf import OmegaConf

from torchrl_demoaug.learner.evaluation import TRANSFER_FILE, TRANSFER_SCORES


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
    header = ("| experiment | seed | episodes | this project's sim (MuJoCo) | panda-gym (PyBullet) "
              "| panda-gym, the fingers open at the start | hardware twin | hardware twin, stretched steps |")
    lines = [header, "|---|---|---|---|---|---|---|---|"]
    for name, seeds in sorted(runs.items()):
        for columns in seeds:
            path = columns["record"] / TRANSFER_FILE
            if path.is_file():
                transfer = json.loads(path.read_text())
                seed = OmegaConf.load(columns["record"] / "train_config.yaml").seed
                scores = " | ".join(f"{transfer[key]:.3f}" if key in transfer else "-"
                                    for key in TRANSFER_SCORES)
                lines.append(f"| {name} | {seed} | {transfer['episodes']} | {scores} |")
    return lines if len(lines) > 2 else []


def first_reaching(reference: dict[str, np.ndarray], threshold: float) -> str:
    reached = np.flatnonzero(reference["mean"] >= threshold)
    return f"{int(reference['episodes'][reached[0]]):,} episodes" if len(reached) else "not reached"
