"""Statistical checks at the sample sizes the issues name (run with: pytest -m slow)."""

import pytest

from torchrl_demoaug.demos.augment import DemoAugmenter
from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.oracles import run_oracle
from torchrl_demoaug.tasks import make_task

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("demo", ["push_pickup", "pick_and_place"])
def test_shipped_recordings_augment_into_mostly_successes(demo):
    recording = load_shipped(demo)
    sim = TaskSimulation(make_task(recording.task), num_worlds=64, seed=0)
    augmenter = DemoAugmenter(sim, recording, seed=0)
    for _ in range(4):  # 256 attempts
        augmenter.run_batch()
    sim.close()
    # Measured 0.982 (push_pickup) and 0.973 (pick_and_place) over 512 attempts (docs/BENCHMARKS.md):
    # the bar lets through about twice the failures.
    assert augmenter.successes / augmenter.attempts >= 0.94


@pytest.mark.parametrize("task", ["reach", "push", "pick_and_place", "stack"])
def test_oracle_over_1000_episodes(task):
    assert run_oracle(task, num_episodes=1000, seed=2024, num_worlds=100) >= 0.95
