"""Import a new VR recording without knowing its cut, and see at once whether it is good.

    python scripts/import_recording.py my_recording.txt task=pick_and_place
    python scripts/import_recording.py push_try.txt task=push style=drag attempts=256
    python scripts/import_recording.py my_recording.txt task=stack trim_end=800

Prints the cut the importer chose (trim start and end, z offset, segment
frames) and why (the frames of the gripper events, distances and speeds),
writes ``<out_dir>/<stem>_cut.png`` (position and gripper width over the
frames with the cut and the segments marked, and the 3-D path) and the
cut demonstration ``<out_dir>/<stem>.jsonl`` (usable as demo.name= of
scripts/augment_demo.py), then runs ``attempts`` augmentation attempts at
the training settings and prints the success share, why the failed attempts
failed, and how much of the start and goal area the kept ones cover; the
figure ``<out_dir>/<stem>_attempts.png`` draws kept and failed attempts
apart. A recording that does not do the task is refused with what is missing. Settings:
conf/import_recording.yaml, overridden as key=value after the file.
"""

from __future__ import annotations

import sys
from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException

from torchrl_demoaug.demos.auto_cut import auto_cut
from torchrl_demoaug.demos.behind import pushes_from_behind
from torchrl_demoaug.demos.format import DemoFormatError
from torchrl_demoaug.demos.oculus import import_oculus
from torchrl_demoaug.demos.recording_review import augment_attempts, plot_attempts, plot_cut
from torchrl_demoaug.demos.vr_reader import read_vr_frames
from torchrl_demoaug.errors import one_line_errors

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


@one_line_errors
def main(argv: list[str]) -> int:
    if argv[:1] in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    if not argv or "=" in argv[0]:
        print(__doc__)
        return 2
    path = Path(argv[0])
    # Composed as Hydra does (the tracking group: tracking=paper), so an unknown key is refused.
    with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
        try:
            cfg = compose("import_recording", overrides=argv[1:])
        except ConfigCompositionException as error:
            # Hydra's text over several lines, without its hint to append a key (a typo is not one to add).
            said = " ".join(line.strip() for line in str(error).split("Config search path")[0].splitlines()
                            if line.strip() and "append" not in line)
            raise ValueError(f"{said} (the settings: conf/import_recording.yaml)") from None
    overrides = {k: cfg[k] for k in ("trim_start", "trim_end", "z_offset") if cfg[k] is not None}
    if cfg.segment_frames is not None:
        overrides["segment_frames"] = {str(k): int(v) for k, v in cfg.segment_frames.items()}
    try:
        demo = import_oculus(path, cfg.task, cfg.style, cut=cfg.cut, **overrides)
    except DemoFormatError as error:
        print(f"refused: {error}")
        return 1
    s = demo.source
    print(f"{path.name}: {s['n_frames_in_file']} frames, task {cfg.task}" + (f", style {s['style']}" if s["style"] else ""))
    print(f"cut ({s['cut']}): frames {s['trim_start']}-{s['trim_end']} ({demo.n_frames} kept), z offset {s['z_offset']:+.3f} m, "
          f"segments {s['segment_frames'] or 'none'}" + (f"; set by you: {', '.join(s['overridden'])}" if s["overridden"] else ""))
    if s["cut"] == "auto":
        for reason in auto_cut(path, read_vr_frames(path), cfg.task, cfg.style).reasons:
            print(f"  - {reason}")
    out_dir = Path(cfg.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figure = out_dir / f"{path.stem}_cut.png"
    plot_cut(path, demo, figure)
    saved = demo.save(out_dir / f"{path.stem}.jsonl")
    print(f"figure: {figure}\ndemonstration: {saved}")
    if pushes_from_behind(demo) and not cfg.tracking.steer_push:
        print("a push from behind: the steered push is off; tracking.steer_push=true (the default) steers the hand "
              "behind where the block is (docs/DEMOS.md, \"Path options\")")
    if cfg.attempts > 0:
        augmenter, attempts = augment_attempts(demo, cfg)
        print(f"augmentation (gripper scale {cfg.gripper_action_scale}, {cfg.noise_process} noise): "
              f"{augmenter.successes} of {augmenter.attempts} attempts succeeded, share "
              f"{augmenter.success_share:.3f}, {augmenter.draws_solved} of {augmenter.draws} draws of starts and goals "
              f"({augmenter.retries} retries each); failed: {augmenter.failures.summary() or 'none'}")
        figure = out_dir / f"{path.stem}_attempts.png"
        for line in plot_attempts(demo, attempts, figure):
            print(f"  coverage, {line}")
        print(f"attempts figure: {figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
