"""scripts/plot.py and scripts/results.py (torchrl_demoaug.records): curves and the first-epoch-at-threshold
table from run directories, and records filed under results/."""

import subprocess
import sys
from pathlib import Path

from torchrl_demoaug.records.curves import plot
from torchrl_demoaug.records.reading import load_runs

ROOT = Path(__file__).resolve().parents[1]
COLUMNS = "epoch,eval_success,train_success,env_steps,episodes,wall_clock_s"


def write_run(directory: Path, name: str, eval_success: list[float]) -> None:
    directory.mkdir(parents=True)
    (directory / "train_config.yaml").write_text(f"name: {name}\nenv: {{task: push}}\ndemo: {{source: none}}\n")
    rows = [f"{k},{s},{s / 2},{(k + 1) * 8000},{(k + 1) * 160},{(k + 1) * 10.0}" for k, s in enumerate(eval_success)]
    (directory / "metrics.csv").write_text("\n".join([COLUMNS, *rows]) + "\n")


def run_plot(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "plot.py"), *args],
                          capture_output=True, text=True, check=check)


def test_table_reports_the_first_epoch_the_seed_mean_reaches_the_threshold(tmp_path):
    # seed means per epoch: 0.1, 0.5, 0.85, 0.9 -> first >= 0.8 at epoch 2 (24,000 steps, 30 s)
    write_run(tmp_path / "a" / "s0", "fast", [0.0, 0.4, 0.8, 0.9])
    write_run(tmp_path / "a" / "s1", "fast", [0.2, 0.6, 0.9, 0.9, 1.0])  # the longer seed is cut to the common 4
    write_run(tmp_path / "b" / "s0", "slow", [0.0, 0.1, 0.2, 0.3])
    write_run(tmp_path / "c" / "s0", "float32", [0.5, 0.8999999761581421])  # 36 of 40 as a float32 mean
    out = run_plot(str(tmp_path), "--out", str(tmp_path / "curves.png"), "--per-seed", "0.9").stdout
    fast = next(line for line in out.splitlines() if line.startswith("| fast"))
    slow = next(line for line in out.splitlines() if line.startswith("| slow"))
    assert fast == "| fast | 2 | 4 | 0.90 ± 0.00 | 2 | 24,000 | 30 |"
    assert "not reached" in slow
    assert "| float32 | 0.90 | 1 of 1 | 320 ± 0 |" in out
    assert (tmp_path / "curves.png").stat().st_size > 0


def test_training_success_and_wall_clock_curves_and_an_empty_directory(tmp_path):
    write_run(tmp_path / "s0", "push", [0.1, 0.2])
    run_plot(str(tmp_path), "--y", "train_success", "--x", "episodes", "--out", str(tmp_path / "train.png"))
    assert (tmp_path / "train.png").is_file()
    run_plot(str(tmp_path), "--x", "wall_clock_s", "--out", str(tmp_path / "clock.png"))
    assert (tmp_path / "clock.png").is_file()
    empty = tmp_path / "empty"
    empty.mkdir()
    failed = run_plot(str(empty), check=False)
    assert failed.returncode != 0 and "no metrics.csv under" in failed.stderr


def test_the_wall_clock_with_the_demo_buffer_starts_after_the_runs_setup(tmp_path):
    import json

    write_run(tmp_path / "with" / "s0", "cloned", [0.9, 1.0])
    (tmp_path / "with" / "s0" / "provenance.json").write_text(json.dumps({"segments": [{"setup_s": 75.5}, {"setup_s": None}]}))
    write_run(tmp_path / "without" / "s0", "older", [0.5])  # a record made before setup_s was kept
    runs = load_runs([tmp_path])
    assert runs["cloned"][0]["wall_clock_with_buffer_s"].tolist() == [85.5, 95.5]  # the first segment's setup
    assert runs["older"][0]["wall_clock_with_buffer_s"].tolist() == [10.0]
    run_plot(str(tmp_path), "--x", "wall_clock_with_buffer_s", "--out", str(tmp_path / "total.png"))
    assert (tmp_path / "total.png").stat().st_size > 0


def test_a_reference_is_drawn_on_the_episode_axis_and_its_threshold_epoch_reported(tmp_path):
    write_run(tmp_path / "runs" / "s0", "push", [0.1, 0.2, 0.3])
    reference = tmp_path / "reference.csv"
    # seed means 0.0, 0.45, 0.85: first >= 0.8 after its epoch 2, i.e. 3 x 1280 episodes
    reference.write_text("epoch,seed_a,seed_b\n0,0.0,0.0\n1,0.4,0.5\n2,0.8,0.9\n3,1.0,1.0\n")
    out = run_plot(str(tmp_path / "runs"), "--x", "episodes", "--reference", str(reference),
                   "--out", str(tmp_path / "ref.png")).stdout
    assert "paper code: seed mean first >= 80% after 3,840 episodes" in out
    assert (tmp_path / "ref.png").is_file()


def test_a_reference_on_the_epoch_or_wall_clock_axis_or_with_bad_columns_is_refused(tmp_path):
    write_run(tmp_path / "runs" / "s0", "push", [0.1])
    reference = tmp_path / "reference.csv"
    reference.write_text("epoch,seed_a\n0,0.0\n")
    failed = run_plot(str(tmp_path / "runs"), "--reference", str(reference), check=False)
    assert failed.returncode != 0 and "needs --x episodes" in failed.stderr
    failed = run_plot(str(tmp_path / "runs"), "--x", "wall_clock_s", "--reference", str(reference), check=False)
    assert failed.returncode != 0 and "no wall clock of this machine" in failed.stderr
    reference.write_text("round,seed_a\n0,0.0\n")
    failed = run_plot(str(tmp_path / "runs"), "--x", "episodes", "--reference", str(reference), check=False)
    assert failed.returncode != 0 and "needs an 'epoch' column" in failed.stderr


def test_records_are_filed_with_their_status_and_cut_ones_stay_out_of_figures(tmp_path):
    import json

    for seed, status in ((0, "complete"), (1, "running")):
        run = tmp_path / "runs" / f"s{seed}"
        write_run(run, "push_drag", [0.2, 0.9])
        (run / "train_config.yaml").write_text(f"name: push_drag\nseed: {seed}\nenv: {{task: push}}\ndemo: {{source: human}}\n")
        segment = {"started": f"2026-12-16T10:0{seed}:00+00:00", "git_commit": "abc"}
        (run / "provenance.json").write_text(json.dumps({"segments": [segment], "status": status}))
    results = tmp_path / "results"
    filed = subprocess.run([sys.executable, str(ROOT / "scripts" / "results.py"), *map(str, sorted((tmp_path / "runs").iterdir())),
                            "--into", str(results)], capture_output=True, text=True, check=True).stdout
    assert "seed0 (complete)" in filed and "seed1 (cut)" in filed
    record = results / "push" / "push_drag" / "seed1"
    assert sorted(p.name for p in record.iterdir()) == ["metrics.csv", "provenance.json", "train_config.yaml"]
    assert json.loads((record / "provenance.json").read_text())["status"] == "cut"
    out = run_plot(str(results), "--out", str(tmp_path / "curves.png")).stdout
    assert "left out (cut)" in out and "| push_drag | 1 |" in out
    assert "| push_drag | 0.80 | 1 of 1 |" in out
    # Another run filed at the same place is refused: a record is never silently replaced.
    other = tmp_path / "runs" / "s0" / "provenance.json"
    other.write_text(other.read_text().replace("10:00", "11:00"))
    refused = subprocess.run([sys.executable, str(ROOT / "scripts" / "results.py"), str(tmp_path / "runs" / "s0"),
                              "--into", str(results)], capture_output=True, text=True, check=False)
    assert refused.returncode != 0 and "holds the record of another run" in refused.stderr


def test_a_record_keeps_the_metadata_of_the_demo_buffer_its_run_read(tmp_path):
    import json

    buffer = tmp_path / "demo_buffers" / "agent" / "buffer"
    buffer.mkdir(parents=True)
    metadata = {"task": "pick_and_place", "demo_source": {"kind": "trained_agent", "run": "~/runs/x/seed0"}}
    (buffer / "demo_buffer.json").write_text(json.dumps(metadata))
    run = tmp_path / "runs" / "s0"
    write_run(run, "pick_and_place_non_human", [0.2, 0.9])
    (run / "train_config.yaml").write_text(
        f"name: pick_and_place_non_human\nseed: 0\nenv: {{task: pick_and_place}}\ndemo: {{source: non_human, buffer: {buffer}}}\n"
    )
    segment = {"started": "2026-12-16T10:00:00+00:00", "git_commit": "abc"}
    (run / "provenance.json").write_text(json.dumps({"segments": [segment], "status": "complete"}))
    file_run = [sys.executable, str(ROOT / "scripts" / "results.py"), str(run), "--into", str(tmp_path / "results")]
    subprocess.run(file_run, capture_output=True, text=True, check=True)
    record = tmp_path / "results" / "pick_and_place" / "pick_and_place_non_human" / "seed0"
    assert json.loads((record / "demo_buffer.json").read_text()) == metadata
    # A buffer whose metadata is gone would leave the record silent about its demonstration: refused.
    (buffer / "demo_buffer.json").unlink()
    refused = subprocess.run(file_run, capture_output=True, text=True, check=False)
    assert refused.returncode != 0 and "whose demo_buffer.json is gone" in refused.stderr


def test_the_legend_counts_one_seed_in_the_singular(tmp_path):
    write_run(tmp_path / "one" / "s0", "alone", [0.1, 0.2])
    write_run(tmp_path / "two" / "s0", "pair", [0.1, 0.2])
    write_run(tmp_path / "two" / "s1", "pair", [0.3, 0.4])
    figure = plot(load_runs([tmp_path]), "epoch", "eval_success", tmp_path / "c.png", "")
    labels = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert labels == ["alone (1 seed)", "pair (2 seeds)"]


def test_no_two_curves_look_alike_past_ten(tmp_path):
    for k in range(12):  # the stack figure's twelve experiments; the colour cycle has ten
        write_run(tmp_path / f"arm{k}" / "s0", f"arm{k:02d}", [0.1, 0.2])
    figure = plot(load_runs([tmp_path]), "epoch", "eval_success", tmp_path / "c.png", "")
    styles = {(line.get_linestyle(), line.get_color()) for line in figure.axes[0].get_lines()}
    assert len(styles) == 12


def test_a_record_keeps_the_final_policys_evaluation_only_if_it_scored_the_last_epoch(tmp_path):
    import json

    run = tmp_path / "runs" / "s0"
    write_run(run, "push_quick", [0.5, 0.9, 0.95])
    (run / "train_config.yaml").write_text("name: push_quick\nseed: 0\nenv: {task: push}\ndemo: {source: human}\n")
    segment = {"started": "2026-12-16T10:00:00+00:00", "git_commit": "abc"}
    (run / "provenance.json").write_text(json.dumps({"segments": [segment], "status": "complete"}))
    evaluation = {"episodes": 200, "success": 0.955, "seed": 123, "epoch": 2, "blocks": {"object0": 0.955}}
    (run / "evaluation.json").write_text(json.dumps(evaluation))
    file_run = [sys.executable, str(ROOT / "scripts" / "results.py"), str(run), "--into", str(tmp_path / "results")]
    subprocess.run(file_run, capture_output=True, text=True, check=True)
    record = tmp_path / "results" / "push" / "push_quick" / "seed0"
    assert json.loads((record / "evaluation.json").read_text()) == evaluation
    out = run_plot(str(tmp_path / "results"), "--out", str(tmp_path / "curves.png"), "--log-x", "--x", "env_steps").stdout
    assert "| push_quick | 0 | 24,000 | 0.5 | - | - | 0.955 (200) | complete |" in out
    # The run trained on after its evaluation: the record would claim a policy it no longer has.
    write_run(tmp_path / "longer", "push_quick", [0.5, 0.9, 0.95, 0.9])
    (run / "metrics.csv").write_text((tmp_path / "longer" / "metrics.csv").read_text())
    refused = subprocess.run(file_run, capture_output=True, text=True, check=False)
    assert refused.returncode != 0 and "scored the checkpoint of epoch 2, but the run's last epoch is 3" in refused.stderr
    assert json.loads((record / "evaluation.json").read_text()) == evaluation  # the filed record is untouched


def test_the_transfer_table_shows_each_sim_a_record_was_scored_in(tmp_path):
    import json

    for seed, scores in enumerate([{"panda_gym": 0.5}, {"panda_gym": 0.25, "panda_gym_open_start": 0.5, "twin": 0.75,
                                                         "twin_stretched": 0.8}]):
        record = tmp_path / f"seed{seed}"
        write_run(record, "push_quick", [0.9])
        with (record / "train_config.yaml").open("a") as config:
            config.write(f"seed: {seed}\n")
        (record / "transfer.json").write_text(json.dumps({"episodes": 4, "seed": 123, "epoch": 0, "own": 1.0, **scores}))
    out = run_plot(str(tmp_path), "--out", str(tmp_path / "curves.png")).stdout
    assert "| push_quick | 0 | 4 | 1.000 | 0.500 | - | - | - |" in out  # scored in panda-gym only
    assert "| push_quick | 1 | 4 | 1.000 | 0.250 | 0.500 | 0.750 | 0.800 |" in out
