"""A trained policy's success over a grid of perturbed physics and sensing.

Rows: nominal, each factor alone, all combined; columns: the perturbations asked for
(presets or mappings of ranges, sim/randomization.py). Every cell evaluates the
deterministic policy in the same episodes (the task's start and goal draws do not
depend on the randomisation), so differences between cells come from the
perturbation alone, up to the draws of the perturbed parameters themselves.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from torchrl_demoaug.sim.randomization import FACTORS, Randomization

NOMINAL, COMBINED = "nominal", "all combined"


def parse_perturbation(spec: str, index: int = 0) -> tuple[str, Randomization]:
    """``light`` / ``paper_hardware`` (a preset) or a JSON mapping of ranges
    (``'{"preset": "light", "action_latency": [0, 2]}'``), optionally named ``NAME=SPEC``:
    its column name (a mapping without a name is ``custom<index>``) and ranges."""
    spec = spec.strip()
    name = None
    if not spec.startswith("{") and "=" in spec:
        name, spec = (part.strip() for part in spec.split("=", 1))
    if spec.startswith("{"):
        try:
            mapping = json.loads(spec)
        except json.JSONDecodeError as error:
            raise ValueError(f"perturbation {spec!r} is not valid JSON: {error}") from error
        return name or f"custom{index}", Randomization.from_config(mapping)
    return name or spec, Randomization.from_config(spec)


def grid_rows(columns: dict[str, Randomization]) -> list[str]:
    """Nominal, the factors any column changes (in the dataclass's order), all combined."""
    active = {f for r in columns.values() for f in r.active_factors()}
    return [NOMINAL, *[f for f in FACTORS if f in active], COMBINED]


def cell(randomization: Randomization, row: str) -> Randomization | None:
    """The perturbation of one cell; None where the column leaves the row's factor nominal."""
    if row == NOMINAL:
        return Randomization()
    if row == COMBINED:
        return randomization
    return randomization.only(row) if row in randomization.active_factors() else None


def evaluate_grid(
    columns: dict[str, Randomization], success_of: Callable[[Randomization], float]
) -> tuple[list[str], np.ndarray]:
    """``success [rows, columns]`` (NaN where a column leaves a factor alone); the nominal row is
    evaluated once and shared by every column."""
    rows = grid_rows(columns)
    table = np.full((len(rows), len(columns)), np.nan)
    nominal = success_of(Randomization())
    for j, r in enumerate(columns.values()):
        for i, row in enumerate(rows):
            perturbation = cell(r, row)
            if perturbation is not None:
                table[i, j] = nominal if row == NOMINAL else success_of(perturbation)
    return rows, table


def markdown_table(rows: list[str], columns: list[str], table: np.ndarray) -> str:
    lines = ["| perturbation | " + " | ".join(columns) + " |", "|---|" + "---|" * len(columns)]
    for row, values in zip(rows, table):
        lines.append(f"| {row} | " + " | ".join("-" if np.isnan(v) else f"{v:.3f}" for v in values) + " |")
    return "\n".join(lines)


def heat_map(rows: list[str], columns: list[str], table: np.ndarray, path: Path, title: str = "") -> Path:
    """The grid as a heat map (success 0..1, the value written in every cell) in a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2.0 + 1.6 * len(columns), 1.0 + 0.45 * len(rows)))
    image = ax.imshow(np.ma.masked_invalid(table), cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto")
    long = max(map(len, columns)) > 12
    ax.set_xticks(range(len(columns)), labels=columns, rotation=20 if long else 0, ha="right" if long else "center")
    ax.set_yticks(range(len(rows)), labels=rows)
    for i in range(len(rows)):
        for j in range(len(columns)):
            v = table[i, j]
            text = "-" if np.isnan(v) else f"{v:.2f}"
            ax.text(j, i, text, ha="center", va="center", color="0.5" if np.isnan(v) else "white" if v < 0.6 else "black")
    fig.colorbar(image, ax=ax, label="success")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
