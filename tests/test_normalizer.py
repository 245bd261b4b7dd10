"""The running mean / std normaliser of observations and goals (learner/normalizer.py)."""

import numpy as np
import torch
from tensordict import TensorDict

from torchrl_demoaug.learner.normalizer import ObservationGoalNormalizer, RunningNormalizer


def test_the_statistics_are_those_of_every_row_seen_so_far():
    rng = np.random.default_rng(0)
    batches = [rng.normal(3.0, 2.0, size=(n, 4)) for n in (7, 50, 1)]
    normalizer = RunningNormalizer(4, eps=0.01, clip=5.0)
    for batch in batches:
        normalizer.update(torch.as_tensor(batch, dtype=torch.float32))
    seen = np.concatenate(batches).astype(np.float32).astype(np.float64)
    assert normalizer.count.item() == len(seen)
    assert np.allclose(normalizer.mean.numpy(), seen.mean(0), atol=1e-5)
    assert np.allclose(normalizer.std.numpy(), seen.std(0), atol=1e-5)  # population std, as the paper code's
    x = torch.as_tensor(seen[:5], dtype=torch.float32)
    assert torch.allclose(normalizer(x), (x - normalizer.mean) / normalizer.std, atol=1e-6)


def test_a_constant_input_is_floored_at_eps_and_outliers_clipped():
    normalizer = RunningNormalizer(2, eps=0.01, clip=5.0, raw_clip=200.0)
    normalizer.update(torch.tensor([[1.0, -3.0]] * 10))
    assert torch.allclose(normalizer.std, torch.tensor([0.01, 0.01]))  # no division by zero
    assert torch.equal(normalizer(torch.tensor([[1.0, -2.0]])), torch.tensor([[0.0, 5.0]]))  # 100 sigma, clipped to 5
    # raw values are clipped before they enter the statistics: one 1e9 does not swamp them
    normalizer = RunningNormalizer(1, raw_clip=200.0)
    normalizer.update(torch.tensor([[1e9], [0.0]]))
    assert normalizer.mean.item() == 100.0


def test_observations_and_goals_are_normalised_at_the_root_and_under_next():
    normalizer = ObservationGoalNormalizer(3, 2)
    normalizer.update(torch.tensor([[1.0, 2.0, 3.0], [3.0, 2.0, 1.0]]), torch.tensor([[0.0, 1.0], [2.0, 1.0]]))
    td = TensorDict({"observation": torch.tensor([[3.0, 2.0, 3.0]]), "desired_goal": torch.tensor([[2.0, 1.0]]),
                     "next": {"observation": torch.tensor([[1.0, 2.0, 1.0]]), "desired_goal": torch.tensor([[0.0, 1.0]])}}, [1])
    out = normalizer(td)
    assert torch.allclose(out["observation_norm"], torch.tensor([[1.0, 0.0, 1.0]]))
    assert torch.allclose(out["goal_norm"], torch.tensor([[1.0, 0.0]]))
    assert torch.allclose(out["next", "observation_norm"], torch.tensor([[-1.0, 0.0, -1.0]]))
    assert torch.allclose(out["next", "goal_norm"], torch.tensor([[-1.0, 0.0]]))
