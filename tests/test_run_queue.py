"""scripts/run_queue.py (torchrl_demoaug.records.run_queue): results runs started, shared demo buffers made once,
finished runs filed, done ones skipped."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from torchrl_demoaug.records import run_queue

ROOT = Path(__file__).resolve().parents[1]


def test_unknown_presets_and_bad_seeds_are_refused():
    with pytest.raises(SystemExit, match="no preset conf/exp/push_dragg.yaml; known: .*push_drag"):
        run_queue.parse_arm("push_dragg:0")
    with pytest.raises(SystemExit, match="seeds must be integers"):
        run_queue.parse_arm("push_drag:0,one")
    assert run_queue.parse_arm("push_drag:0,2") == ("push_drag", [0, 2])


def test_the_shared_demo_buffer_is_made_with_the_runs_settings(tmp_path):
    cfg = run_queue.arm_config("push_drag", ["demo.n_episodes=300"])
    buffer, command = run_queue.demo_buffer_command(cfg, tmp_path)
    assert buffer == tmp_path / "demo_buffers" / "push_push_drag_300_authors_g0.3" / "buffer"
    for setting in ("task=push", "demo.name=push_drag", "n_episodes=300", "gripper_action_scale=0.3",
                    "noise.process=authors", "noise.sigma=[0.0,0.3]", "tracking.position_gain=10.0", "clock=false"):
        assert setting in command
    # A run with the episode clock reads a buffer whose observations carry it.
    buffer, command = run_queue.demo_buffer_command(run_queue.arm_config("stack_quick_clock", []), tmp_path)
    assert buffer.parent.name.endswith("_clock") and "clock=true" in command
    assert run_queue.demo_buffer_command(run_queue.arm_config("push_baseline", []), tmp_path) is None
    # Another tracking gain is another buffer (stack_curriculum's stiffer tracking).
    buffer, command = run_queue.demo_buffer_command(run_queue.arm_config("stack_curriculum", []), tmp_path)
    assert buffer.parent.name == "stack_stack_5000_authors_g0.3_p20" and "tracking.position_gain=20.0" in command
    assert "retries=0" in command
    # Retried draws make another buffer, named so; a buffer made under each run's randomisation is not shared.
    buffer, command = run_queue.demo_buffer_command(run_queue.arm_config("pick_and_place_human_paths", []), tmp_path)
    assert buffer.parent.name.endswith("_retries2") and "retries=2" in command and "tracking.contact_radius=0.03" in command
    randomized = run_queue.arm_config("pick_and_place_quick_retry_2k_transfer_momentum", [])
    assert run_queue.demo_buffer_command(randomized, tmp_path) is None



def test_a_run_with_a_checkpoint_is_resumed_and_a_finished_one_skipped(tmp_path):
    run = run_queue.Run("push_drag", 0, tmp_path / "seed0")
    assert run.status() == "new"
    (run.directory / "checkpoint.writing").mkdir(parents=True)  # a first checkpoint cut half-way is not one
    assert run.status() == "new"
    (run.directory / "checkpoint").mkdir()
    (run.directory / "checkpoint" / "state.pt").write_bytes(b"")
    assert run.status() == "resumable"
    (run.directory / "provenance.json").write_text(json.dumps({"status": "complete"}))
    assert run.status() == "complete"


def test_a_non_human_arm_shares_the_buffer_of_the_agent_that_made_its_demonstration(tmp_path):
    run = tmp_path / "pick_and_place_human" / "seed0"
    run.mkdir(parents=True)
    cfg = run_queue.arm_config("pick_and_place_non_human", [f"demo.policy_run={run}"])
    buffer, command = run_queue.demo_buffer_command(cfg, tmp_path)
    assert buffer.parent.name == "pick_and_place_agent_pick_and_place_human_seed0_5000_authors_g0.3"
    assert f"demo.policy_run={run}" in command and not any(c.startswith("demo.name=") for c in command)
    # The scripted oracle's demonstration (no policy_run): each run makes its own buffer.
    assert run_queue.demo_buffer_command(run_queue.arm_config("pick_and_place_non_human", []), tmp_path) is None
    missing = run_queue.arm_config("pick_and_place_non_human", [f"demo.policy_run={tmp_path / 'nowhere'}"])
    with pytest.raises(SystemExit, match="no such training run directory"):
        run_queue.demo_buffer_command(missing, tmp_path)

def queue(tmp_path: Path, *args: str) -> str:
    env = {**os.environ, "WANDB_MODE": "offline", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    result = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "run_queue.py"), *args, "--root", str(tmp_path / "runs"),
         "--into", str(tmp_path / "results"), "--", "scale=ci", "epochs=1", "logger.wandb=false", "video_every=0",
         "demo.n_episodes=16"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900, check=False,
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-4000:]
    return result.stdout


@pytest.mark.slow  # two training runs and a shared buffer: 90-100 s
def test_a_demo_arm_runs_reads_its_shared_buffer_is_filed_and_is_skipped_next_time(tmp_path):
    out = queue(tmp_path, "push_drag:0")
    assert "making the demo buffer" in out and "done push_drag seed 0" in out
    record = tmp_path / "results" / "push" / "push_drag" / "seed0"
    provenance = json.loads((record / "provenance.json").read_text())
    assert provenance["status"] == "complete"
    assert provenance["segments"][0]["machine"]["torch_threads"] == 1  # what the updates ran on
    assert json.loads((record / "demo_buffer.json").read_text())["n_episodes"] == 16
    config = (tmp_path / "runs" / "push" / "push_drag" / "seed0" / "train_config.yaml").read_text()
    assert "torch_threads: 1" in config and "push_push_drag_16_authors_g0.3/buffer" in config

    again = queue(tmp_path, "push_drag:0")
    assert "complete already: push_drag seed 0" in again
    assert "making the demo buffer" not in again and "started" not in again


def test_a_killed_queue_stops_its_runs_and_a_second_trainer_cannot_join_one(tmp_path):
    import signal
    import time

    env = {**os.environ, "WANDB_MODE": "offline", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    command = [sys.executable, str(ROOT / "scripts" / "run_queue.py"), "push_baseline:0", "--root", str(tmp_path / "runs"),
               "--into", str(tmp_path / "results"), "--", "scale=ci", "epochs=50", "logger.wandb=false",
               "video_every=0"]
    queue_process = subprocess.Popen(command, cwd=tmp_path, env=env, stdout=subprocess.PIPE, text=True)
    run = tmp_path / "runs" / "push" / "push_baseline" / "seed0"
    lock = run / ".training"
    deadline = time.monotonic() + 300
    while not (lock.is_file() and lock.read_text().startswith("pid") and (run / "train_config.yaml").is_file()):
        assert time.monotonic() < deadline and queue_process.poll() is None, "the run never started"
        time.sleep(0.5)
    trainer = int(lock.read_text().split()[1])
    # The same run started by hand beside the queue's is refused (a resume would interleave checkpoints).
    second = subprocess.run([sys.executable, str(ROOT / "scripts" / "train.py"), f"resume={run}"], cwd=tmp_path,
                            env=env, capture_output=True, text=True, timeout=300, check=False)
    assert second.returncode != 0 and "is being trained by another process" in second.stderr
    queue_process.send_signal(signal.SIGTERM)
    out, _ = queue_process.communicate(timeout=120)
    assert "stopped push_baseline seed 0: resumable" in out
    with pytest.raises(ProcessLookupError):
        os.kill(trainer, 0)


def test_a_shared_buffer_is_made_by_one_queue_while_another_waits_for_it(tmp_path):
    import fcntl
    import threading

    buffer, marker = tmp_path / "demo_buffers" / "push_x" / "buffer", tmp_path / "made"
    make = [sys.executable, "-c", f"open({str(marker)!r}, 'a').write('x')"]
    (tmp_path / "demo_buffers").mkdir()
    with (tmp_path / "demo_buffers" / "push_x.making").open("a") as first_maker:
        fcntl.flock(first_maker, fcntl.LOCK_EX)
        second = threading.Thread(target=run_queue.make_shared_buffer, args=(buffer, make, "push_drag"))
        second.start()
        second.join(timeout=2)
        assert second.is_alive() and not marker.exists()  # waits for the first maker
        buffer.mkdir(parents=True)
        (buffer / run_queue.METADATA_FILE).write_text("{}")  # the first maker's buffer is whole
    second.join(timeout=10)
    assert not second.is_alive() and not marker.exists()  # and reads it instead of making another
    run_queue.make_shared_buffer(tmp_path / "demo_buffers" / "push_y" / "buffer", make, "push_drag")
    assert marker.read_text() == "x"  # no buffer there, no other maker: it is made
