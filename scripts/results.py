"""File a training run's record under results/, the part of a run that is kept in git.

    python scripts/results.py ~/runs/pick_and_place/pick_and_place_human/seed0 [more run dirs] [--into results]

A record is ``results/<task>/<experiment>/seed<k>/`` with the run's
``metrics.csv``, its resolved ``train_config.yaml`` and its
``provenance.json`` (code, command, machine, time) and, for a run that
read a demo buffer made beforehand (``demo.buffer``), that buffer's
``demo_buffer.json`` (what it was augmented from, how, its success share) and,
when ``scripts/evaluate.py --save`` scored its final policy, ``evaluation.json`` (and with
``--sim panda-gym``, ``transfer.json``);
never its checkpoint, buffer or videos. A run that has not ended on its own (still running, or
killed with the session) is filed with status "cut"; ``scripts/plot.py``
leaves cut records out of figures and tables unless asked.

Filing the same run again (a longer stretch of it) replaces its record; a
record of a different run at the same place is refused unless ``--replace``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.records.filing import file_record


@one_line_errors
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", type=Path, help="training run directories")
    parser.add_argument("--into", type=Path, default=Path("results"))
    parser.add_argument("--replace", action="store_true", help="overwrite a record of a different run")
    args = parser.parse_args()
    for run in args.runs:
        target, status = file_record(run, args.into, args.replace)
        print(f"{run} -> {target} ({status})")


if __name__ == "__main__":
    main()
