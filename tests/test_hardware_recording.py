"""Policies from files, teleoperated demonstrations, and the collector script, on the MuJoCo twin."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from test_hardware_mujoco_twin import make_twin_env

from torchrl_demoaug.demos import format as demo_format
from torchrl_demoaug.hardware import load_policy
from torchrl_demoaug.hardware.teleop import KeyboardTeleop, record_demonstration

REPO = Path(__file__).resolve().parents[1]


class LinearGoalPolicy(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.layer = torch.nn.Linear(19 + 3, 4)

    def forward(self, observation, desired_goal):
        return torch.tanh(self.layer(torch.cat([observation, desired_goal], dim=-1)))


def _inputs():
    return TensorDict({"observation": torch.randn(1, 19), "desired_goal": torch.randn(1, 3)}, batch_size=[1])


def test_load_policy_reads_exported_torchscript_and_pickled_modules(tmp_path):
    torch.manual_seed(0)
    module = LinearGoalPolicy()
    example = _inputs()
    expected = module(example["observation"], example["desired_goal"])
    exported = tmp_path / "policy.pt2"
    torch.export.save(torch.export.export(module, (example["observation"], example["desired_goal"])), exported)
    pickled = tmp_path / "policy_module.pt"
    torch.save(TensorDictModule(module, in_keys=["observation", "desired_goal"], out_keys=["action"]), pickled)
    for path in (exported, pickled):
        action = load_policy(path)(example.clone())["action"]
        assert torch.allclose(action, expected, atol=1e-6), path.name
    not_a_checkpoint = tmp_path / "checkpoint.pt"
    torch.save({"actor": module.state_dict(), "config": {}}, not_a_checkpoint)
    with pytest.raises(TypeError, match="not a policy module"):
        load_policy(not_a_checkpoint)


def test_a_teleoperated_demonstration_is_saved_in_the_demo_format(tmp_path):
    env, twin = make_twin_env("pick_and_place", max_episode_steps=200)
    read_end, write_end = os.pipe()
    teleop = KeyboardTeleop(read_end, speed=1.0)
    # Down three steps (a key press each), close the gripper, mark z_start, up two, finish.
    script = iter(["f", "f", "f", " ", "m", "r", "r", "", "q"])
    poll = teleop.poll

    def typed_then_polled():
        os.write(write_end, next(script).encode())
        return poll()

    teleop.poll = typed_then_polled
    try:
        demonstration = record_demonstration(env, teleop, tmp_path / "demo.jsonl", description="test")
        loaded = demo_format.load(tmp_path / "demo.jsonl", task="pick_and_place")
        assert np.array_equal(loaded.waypoints, demonstration.waypoints) and loaded.n_frames == 9
        z = loaded.waypoints[:, 2]
        assert (np.diff(z[:4]) < 0).all() and (np.diff(z[5:8]) > 0).all()  # down, then up
        assert loaded.segments == {"z_start": 4}
        truth = twin.sim.goals[0, 0]
        assert np.linalg.norm(loaded.goals[0, :2] - truth[:2]) < 0.003  # the goal came from the goal tag
        assert loaded.source["stop_reason"] == "finished by the operator"
    finally:
        os.close(read_end)
        os.close(write_end)
        env.close()
        twin.close()


def test_the_collector_script_runs_episodes_on_the_mujoco_twin(tmp_path):
    torch.manual_seed(0)
    module = LinearGoalPolicy()
    example = _inputs()
    policy = tmp_path / "policy.pt2"
    torch.export.save(torch.export.export(module, (example["observation"], example["desired_goal"])), policy)
    run = tmp_path / "run"
    command = [
        sys.executable,
        str(REPO / "scripts" / "collect_hardware.py"),
        "hardware=mujoco",
        f"policy.path={policy}",
        "episodes=2",
        "max_episode_steps=8",
        f"hydra.run.dir={run}",
    ]
    environment = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    finished = subprocess.run(command, check=False, capture_output=True, text=True, env=environment, timeout=300)
    assert finished.returncode == 0, finished.stderr[-3000:]
    assert "success rate" in finished.stdout
    report = json.loads((run / "report.json").read_text())
    assert [e["steps"] for e in report["episodes"]] == [8, 8] and report["stopped_because"] == "2 episodes done"
    for index in range(2):
        folder = run / "episodes" / f"episode_{index:04d}"
        assert (folder / "steps").is_dir() and (folder / "images").is_dir()


def test_the_hardware_gripper_scale_follows_the_trained_run(tmp_path):
    from omegaconf import OmegaConf

    from torchrl_demoaug.hardware.rig import gripper_action_scale

    run = tmp_path / "run"
    run.mkdir()
    OmegaConf.save(OmegaConf.create({"env": {"task": "push", "gripper_action_scale": 0.3}}), run / "train_config.yaml")
    assert gripper_action_scale(str(run), None) == 0.3
    assert gripper_action_scale("policy.pt2", None) == 1.0  # a bare module: panda-gym's unless told
    assert gripper_action_scale("policy.pt2", 0.3) == 0.3
    with pytest.raises(ValueError, match="was trained with 0.3"):
        gripper_action_scale(str(run), 1.0)


def test_the_hardware_episode_clock_follows_the_trained_run(tmp_path):
    from omegaconf import OmegaConf

    from torchrl_demoaug.hardware.rig import episode_clock

    run, old_run = tmp_path / "run", tmp_path / "old"
    for path, env in ((run, {"task": "stack", "clock": True}), (old_run, {"task": "stack"})):
        path.mkdir()
        OmegaConf.save(OmegaConf.create({"env": env}), path / "train_config.yaml")
    assert episode_clock(str(run), None) is True
    assert episode_clock(str(old_run), None) is False  # a run from before the option
    assert episode_clock("policy.pt2", None) is False
    assert episode_clock("policy.pt2", True) is True
    with pytest.raises(ValueError, match="env.clock=False but the policy .* was trained with True"):
        episode_clock(str(run), False)
