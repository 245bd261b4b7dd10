"""Non-human demonstrations: a policy's episode in the recording scene, made into a Demonstration."""

import json

import numpy as np
import pytest
import torch

from torchrl_demoaug.demos.nonhuman import oracle_demonstration, recording_scene
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.learner import checkpoint
from torchrl_demoaug.learner.demo_sources import agent_demonstration
from torchrl_demoaug.oracles import ScriptedPolicy
from torchrl_demoaug.tasks import make_task

RUN_CONFIG = {"env": {"task": "pick_and_place", "gripper_action_scale": 1.0}}


def oracle_actions(task: str) -> list[np.ndarray]:
    """The scripted oracle's actions in the recording scene (a stand-in for a trained actor)."""
    sim = TaskSimulation(make_task(task), num_worlds=1, seed=0)
    sim.reset_world(0, *recording_scene(task))
    oracle = ScriptedPolicy(sim)
    oracle.reset()
    obs, actions = sim.observe(), []
    for _ in range(sim.task.max_episode_steps):
        actions.append(oracle.act(obs))
        obs = sim.step(actions[-1]).obs
    assert obs.is_success[0]
    sim.close()
    return actions


def fake_run(monkeypatch, actions, config=RUN_CONFIG, epoch=7):
    """Make load_run_policy return a policy that plays ``actions`` (or zeros once they run out)."""
    remaining = iter(actions)

    def policy(td):
        td["action"] = torch.as_tensor(next(remaining, np.zeros((1, 4))), dtype=torch.float32)
        return td

    monkeypatch.setattr(checkpoint, "load_run_policy", lambda run_dir: (policy, config, epoch))


def test_a_trained_agents_episode_becomes_a_demonstration_that_names_its_run(tmp_path, monkeypatch):
    fake_run(monkeypatch, oracle_actions("pick_and_place"))
    (tmp_path / "provenance.json").write_text(json.dumps({"segments": [{"git_commit": "abc123"}]}))
    demo = agent_demonstration("pick_and_place", tmp_path, 1.0)
    assert demo.source["kind"] == "trained_agent"
    assert (demo.source["run"], demo.source["epoch"], demo.source["git_commit"]) == (str(tmp_path), 7, "abc123")
    # The same actions in the same scene: the oracle's own demonstration, frame for frame.
    reference = oracle_demonstration("pick_and_place")
    np.testing.assert_allclose(demo.waypoints, reference.waypoints, atol=1e-6)
    assert demo.segments == reference.segments


def test_an_agent_that_fails_in_the_recording_scene_is_refused(tmp_path, monkeypatch):
    fake_run(monkeypatch, [])
    with pytest.raises(RuntimeError, match="trained_agent episode of 'pick_and_place' did not end in success"):
        agent_demonstration("pick_and_place", tmp_path, 1.0)


@pytest.mark.parametrize(
    "task, scale, message",
    [
        ("push", 1.0, "is a 'pick_and_place' run: its agent cannot demonstrate 'push'"),
        ("pick_and_place", 0.3, "trained at gripper_action_scale 1"),
    ],
)
def test_an_agent_of_another_task_or_gripper_scale_is_refused(tmp_path, monkeypatch, task, scale, message):
    fake_run(monkeypatch, [])
    with pytest.raises(ValueError, match=message):
        agent_demonstration(task, tmp_path, scale)
