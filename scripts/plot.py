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
from pathlib import Path

from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.records.curves import X_LABELS, Y_LABELS, plot
from torchrl_demoaug.records.reading import load_reference, load_runs
from torchrl_demoaug.records.tables import (
    final_policies,
    first_reaching,
    per_seed_thresholds,
    summarize,
    transfer_table,
)


@one_line_errors
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("roots", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=Path("learning_curves.png"))
    parser.add_argument("--x", dest="x_key", choices=list(X_LABELS), default="epoch",
                        help="wall_clock_s: each run's own training time (on a shared machine, as its provenance says); "
                             "wall_clock_with_buffer_s: the same after the run's demo buffer and cloning "
                             "(provenance setup_s; 0 in records made before it was kept)")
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
