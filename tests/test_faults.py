"""Faults a real machine produces, each tried on a run directory: a damaged checkpoint, a
deleted or garbled metrics file, an override that would change what a resumed run is, a
launch that is refused. Each is refused in one line naming what is wrong, or repaired and
said so, and nothing a refused launch touches changes (docs/TRAINING.md, "Faults")."""

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from test_train import ROOT, metrics, train

from torchrl_demoaug.learner.resume import run_changing_overrides

COMMON = ["+exp=pick_and_place_human", "scale=tiny", "demo.n_episodes=4", "demo.num_worlds=8"]


@pytest.fixture(scope="module")
def two_epoch_run(tmp_path_factory) -> Path:
    """A run of two epochs: its checkpoint of epoch 1 and, kept, the one of epoch 0."""
    root = tmp_path_factory.mktemp("faults")
    run = root / "run"
    train(root, *COMMON, "epochs=2", f"hydra.run.dir={run}")
    return run


@pytest.fixture
def run(two_epoch_run, tmp_path) -> Path:
    copy = tmp_path / "run"
    shutil.copytree(two_epoch_run, copy)
    return copy


def snapshot(directory: Path) -> dict[str, str]:
    """Every file of a run directory by its checksum, but the lock (which names the last process that held it)."""
    return {str(p.relative_to(directory)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(directory.rglob("*")) if p.is_file() and p.name != ".training"}


def refused(tmp_path: Path, *overrides: str) -> str:
    """stderr of a train.py launch that must fail in one line (no traceback)."""
    result = train(tmp_path, *overrides, check=False)
    assert result.returncode == 2, result.stderr[-2000:]
    assert "Traceback" not in result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("train.py: error: ")]
    assert len(errors) == 1, result.stderr[-2000:]
    return errors[0]


def test_the_checkpoint_before_the_newest_is_kept_with_a_manifest(run):
    from torchrl_demoaug.learner.checkpoint import find_checkpoint, verify_checkpoint

    newest, previous = find_checkpoint(run), find_checkpoint(run, fallback=True)
    assert (newest.name, previous.name) == ("checkpoint", "checkpoint.previous")
    assert verify_checkpoint(newest)["epoch"] == 1 and verify_checkpoint(previous)["epoch"] == 0
    manifest = verify_checkpoint(newest)
    assert manifest["episodes"] == {"agent": 2 * 2 * 4, "demo": 4}  # two epochs of 2 cycles x 4 worlds
    assert "buffer/storage/demo/observation.memmap" in manifest["files"]


DAMAGES = [
    (lambda c: shutil.rmtree(c / "buffer" / "storage" / "demo"), "buffer/storage/demo/achieved_goal.memmap: missing"),
    (lambda c: (c / "buffer/storage/agent/observation.memmap").open("r+b").truncate(100), "100 bytes, the manifest says"),
    (lambda c: (c / "state.pt").open("r+b").truncate(1000), "state.pt: 1000 bytes"),
    (lambda c: (c / "manifest.json").unlink(), "manifest.json is missing"),
    (lambda c: (c / "buffer/storage/agent/observation.memmap").write_bytes(
        bytes(len((c / "buffer/storage/agent/observation.memmap").read_bytes()))), "differ from the manifest's checksum"),
]


@pytest.mark.parametrize("damage, message", DAMAGES,
                         ids=["demo storage deleted", "memmap truncated", "state cut", "manifest deleted", "memmap zeroed"])
def test_a_damaged_checkpoint_is_refused_naming_the_file(run, damage, message):
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.checkpoint import CheckpointDamaged, load_checkpoint
    from torchrl_demoaug.learner.factories import make_buffer, make_panda_env

    damage(run / "checkpoint")
    cfg = OmegaConf.load(run / "train_config.yaml")
    buffer = make_buffer(cfg, make_panda_env(cfg, 1, 0))
    with pytest.raises(CheckpointDamaged, match=re.escape(message)):
        load_checkpoint(run / "checkpoint", buffer)


def test_a_refused_resume_says_so_in_one_line_and_changes_nothing(run, tmp_path):
    DAMAGES[1][0](run / "checkpoint")
    before = snapshot(run)
    line = refused(tmp_path, f"resume={run}", "epochs=3")
    assert DAMAGES[1][1] in line and f"resume_fallback=true continues from {run / 'checkpoint.previous'}" in line
    assert snapshot(run) == before  # provenance, metrics and checkpoints as they were


def test_the_fallback_resumes_from_the_previous_checkpoint_and_repairs_the_metrics(run, tmp_path):
    (run / "checkpoint" / "buffer" / "storage" / "agent" / "observation.memmap").open("r+b").truncate(100)
    (run / "metrics.csv").write_text("epoch,eval_success\n0,abc\n1,0.")  # garbled as well
    train(tmp_path, f"resume={run}", "epochs=3", "resume_fallback=true")
    rows = metrics(run)
    assert [r["epoch"] for r in rows] == ["0", "1", "2"]  # epoch 1 trained again from the checkpoint of epoch 0
    assert int(rows[-1]["agent_episodes"]) == 3 * 2 * 4
    provenance = json.loads((run / "provenance.json").read_text())
    assert provenance["status"] == "complete" and provenance["segments"][-1]["overrides"][-2:] == ["epochs=3", "resume_fallback=true"]


def test_a_deleted_metrics_file_is_rewritten_from_the_checkpoint(run, tmp_path):
    expected = (run / "metrics.csv").read_text()
    (run / "metrics.csv").unlink()
    result = train(tmp_path, f"resume={run}", "epochs=3")
    assert "rewritten from the checkpoint's copy" in result.stdout + result.stderr
    assert (run / "metrics.csv").read_text().startswith(expected)
    assert [r["epoch"] for r in metrics(run)] == ["0", "1", "2"]


@pytest.mark.parametrize("override", ["env.task=push", "+exp=push_drag", "env=push", "demo.share=0.5",
                                      "buffer.max_agent_episodes=5", "algo.lr_actor=0.1", "seed=3", "~stop.success"])
def test_a_resume_refuses_an_override_that_changes_what_the_run_is(override):
    assert run_changing_overrides([override, "epochs=3", "stop.success=0.9", "torch_threads=2"]) == [override]


def test_a_refused_override_changes_nothing(run, tmp_path):
    before = snapshot(run)
    line = refused(tmp_path, f"resume={run}", "epochs=3", "env.task=push")
    assert "env.task=push would change what the run is" in line and "epochs, stop" in line
    assert snapshot(run) == before
    assert not (run / ".hydra").exists()


def test_a_second_trainer_is_refused_and_changes_nothing(run, tmp_path):
    from torchrl_demoaug.learner.checkpoint import claim_run_directory

    held = claim_run_directory(run, new_run=False)
    before = snapshot(run)
    try:
        line = refused(tmp_path, f"resume={run}", "epochs=3")
    finally:
        held.close()
    assert "is being trained by another process" in line
    assert snapshot(run) == before


def test_a_bad_new_run_is_refused_in_one_line_before_it_writes(tmp_path):
    # seed=abc, a misspelt demo, ...: validate()'s, in test_train.py's bad configs.
    line = refused(tmp_path, "+epoch=3", f"hydra.run.dir={tmp_path / 'new'}")
    assert "+epoch=3: train.py reads no key 'epoch'; did you mean epochs=3?" in line
    assert not (tmp_path / "new").exists() or not any((tmp_path / "new").iterdir())


def test_results_refuses_a_garbled_metrics_file_and_plot_goes_on_without_it(run, tmp_path):
    good = tmp_path / "good"
    shutil.copytree(run, good)
    whole = (run / "metrics.csv").read_bytes()
    cut_mid_row = whole[: len(whole) - len(whole.splitlines()[-1]) // 2]
    for text, message in [(b"\xff\xfe\x00garbage", "not UTF-8 text"), (b"abc", "lacks the column(s) epoch, eval_success"),
                          (cut_mid_row, "cells where the header has")]:
        (run / "metrics.csv").write_bytes(text)
        filed = subprocess.run([sys.executable, str(ROOT / "scripts" / "results.py"), str(run), "--into", str(tmp_path / "results")],
                               capture_output=True, text=True, check=False)
        assert filed.returncode != 0 and message in filed.stderr and "Traceback" not in filed.stderr
    plotted = subprocess.run([sys.executable, str(ROOT / "scripts" / "plot.py"), str(tmp_path), "--out", str(tmp_path / "figure.png")],
                             capture_output=True, text=True, check=False)
    assert plotted.returncode == 0, plotted.stderr[-2000:]
    assert f"left out (unreadable): {run / 'metrics.csv'}" in plotted.stdout


def test_read_metrics_checks_each_row(tmp_path):
    from torchrl_demoaug.learner.metrics import read_metrics

    header = "epoch,eval_success,train_success,env_steps,episodes,wall_clock_s\n"
    cases = [
        (header + "0,0.1,0.1,10,1,1.0\n2,0.2,0.1,20,2,2.0\n", "the epochs are 0, 2, not one row per epoch from 0"),
        (header + "0,0.1,0.1,10,1,1.0\n1,x,0.1,20,2,2.0\n", "line 3: eval_success='x' is not a number"),
        (header + "0,nan,0.1,10,1,1.0\n", "line 2: eval_success=nan"),
        (header, "holds no epoch"),
    ]
    path = tmp_path / "metrics.csv"
    for text, message in cases:
        path.write_text(text)
        with pytest.raises(ValueError, match=re.escape(message)):
            read_metrics(path)
    path.write_text(header + "0,0.1,nan,10,1,1.0\n1,0.2,,20,2,2.0\n")
    assert len(read_metrics(path, last_epoch=1)) == 2  # train_success may be unknown (SB3's records)
    with pytest.raises(ValueError, match="its last epoch is 1, the provenance's is 3"):
        read_metrics(path, last_epoch=3)


def script(name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / f"{name}.py"), *args], capture_output=True, text=True,
                          check=False, timeout=600, env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")})


def test_evaluate_scores_saves_and_explains_a_run(run):
    result = script("evaluate", str(run), "--episodes", "8", "--save", "--why")
    assert result.returncode == 0, result.stderr[-2000:]
    saved = json.loads((run / "evaluation.json").read_text())
    assert saved["episodes"] == 8 and saved["epoch"] == 1 and 0.0 <= saved["success"] <= 1.0
    reasons = [line for line in result.stdout.splitlines() if line.startswith("failed episodes by reason: ")]
    assert len(reasons) == 1
    failed = round(8 * (1 - saved["success"]))
    counted = sum(int(n) for n in re.findall(r"(\d+)(?: \(|,|$)", reasons[0].split(": ", 1)[1]) if n)
    assert counted == failed  # every failed episode has one reason


@pytest.mark.parametrize("name, args, message", [
    ("evaluate", ["/nonexistent/run"], "/nonexistent/run: no such run directory"),
    ("evaluate", ["{run}", "--episodes", "0"], "--episodes 0: evaluate at least one episode"),
    ("import_recording", ["/nonexistent/recording.txt", "task=push"], "/nonexistent/recording.txt"),
])
def test_the_other_scripts_refuse_in_one_line(run, name, args, message):
    result = script(name, *[a.format(run=run) for a in args])
    assert result.returncode in (1, 2) and "Traceback" not in result.stderr + result.stdout
    assert message in result.stderr + result.stdout
