import pytest

from torchrl_demoaug.oracles import run_oracle


@pytest.mark.parametrize("task", ["reach", "push", "pick_and_place", "stack"])
def test_scripted_policy_solves_task(task):
    # 200 random episodes per task, batched; >= 95% proves grasping, lifting and stacking work.
    assert run_oracle(task, num_episodes=200, seed=11) >= 0.95
