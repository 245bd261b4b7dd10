"""scripts/evaluate.py --sim twin: a trained run's policy on the hardware's MuJoCo twin, perception in the
loop, and its score kept in the run's transfer.json beside panda-gym's."""

import json
import os
import subprocess
import sys

from test_train import ROOT, train

from torchrl_demoaug.learner.evaluation import TRANSFER_FILE, save_transfer


def test_a_second_sims_score_is_merged_and_another_checkpoints_file_replaced(tmp_path):
    panda_gym = {"episodes": 100, "seed": 123, "epoch": 7, "own": 0.9, "panda_gym": 0.8}
    save_transfer(tmp_path, panda_gym)
    path, replaced = save_transfer(tmp_path, {"episodes": 100, "seed": 123, "epoch": 7, "own": 0.9, "twin": 0.6})
    assert replaced is None
    merged = json.loads(path.read_text())
    assert merged == {**panda_gym, "twin": 0.6}
    assert list(merged) == ["episodes", "seed", "epoch", "own", "panda_gym", "twin"]  # whichever came first

    path, replaced = save_transfer(tmp_path, {"episodes": 100, "seed": 123, "epoch": 9, "own": 0.95, "twin": 0.7})
    assert "epoch 7 (now 9)" in replaced  # another checkpoint's scores are not mixed in
    assert json.loads(path.read_text()) == {"episodes": 100, "seed": 123, "epoch": 9, "own": 0.95, "twin": 0.7}
    _, replaced = save_transfer(tmp_path, {"episodes": 20, "seed": 5, "epoch": 9, "own": 0.9, "panda_gym": 0.5})
    assert "seed 123 (now 5)" in replaced and "episodes 100 (now 20)" in replaced


def test_the_twin_score_of_a_trained_run_is_saved_beside_panda_gyms(tmp_path):
    run = tmp_path / "run"
    train(tmp_path, "+exp=push_drag", "scale=tiny", "epochs=1", "demo.n_episodes=4", "demo.num_worlds=8",
          f"hydra.run.dir={run}")
    # What an earlier `--sim panda-gym --save` of the same checkpoint, seed and episode count left.
    (run / TRANSFER_FILE).write_text(json.dumps({"episodes": 2, "seed": 123, "epoch": 0, "own": 0.0, "panda_gym": 0.5}))
    environment = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    finished = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "evaluate.py"), str(run), "--episodes", "2", "--sim", "twin", "twin-stretched", "--save"],
        capture_output=True, text=True, env=environment, timeout=600, check=False,
    )
    assert finished.returncode == 0, finished.stderr[-3000:]
    assert "by its physics" in finished.stdout and "time limit (2)" in finished.stdout  # no episode cut short
    assert "stretched steps" in finished.stdout
    saved = json.loads((run / TRANSFER_FILE).read_text())
    assert 0.0 <= saved["twin"] <= 1.0 and 0.0 <= saved["twin_stretched"] <= 1.0
    assert saved["panda_gym"] == 0.5 and saved["epoch"] == 0 and saved["episodes"] == 2
