"""Behaviour cloning before the first episode (algo.bc_pretrain_updates)."""

import pytest
import torch
from tensordict import TensorDict

from torchrl_demoaug.learner.pretraining import clone_demonstrations, cloning_updates


def agent_and_demos(episodes: int = 32, steps: int = 10):
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.agent import make_agent

    cfg = OmegaConf.create({"name": "ddpg", "hidden": [64, 64], "norm_eps": 0.01, "norm_clip": 5.0,
                            "noise_sigma": 0.1, "random_action_share": 0.0})
    agent = make_agent(6, 3, 4, cfg)
    generator = torch.Generator().manual_seed(0)
    observation = 3.0 + 2.0 * torch.randn(episodes, steps, 6, generator=generator)  # far from the normaliser's 0 / 1
    goal = torch.randn(episodes, steps, 3, generator=generator)
    # A demonstrator whose action is a smooth function of what the actor sees.
    action = torch.tanh(0.5 * (observation[..., :4] - 3.0) + goal[..., :1])
    demos = TensorDict({"observation": observation, "desired_goal": goal, "action": action}, [episodes, steps])
    return agent, demos


def cloning_error(agent, demos) -> float:
    rows = agent.normalizer(demos.reshape(-1).clone())
    with torch.no_grad():
        predicted = agent.actor(rows.exclude("action"))["action"]
    return (predicted - demos.reshape(-1)["action"]).pow(2).sum(-1).mean().item()


def test_cloning_fits_the_normaliser_to_the_demos_then_the_actor_to_their_actions():
    agent, demos = agent_and_demos()
    before = cloning_error(agent, demos)
    last = clone_demonstrations(agent, demos, updates=400, batch_size=64, lr=1e-3, seed=0)
    rows = demos.reshape(-1)
    assert agent.normalizer.obs.count.item() == rows.shape[0]  # the statistics are the demo rows' ...
    assert torch.allclose(agent.normalizer.obs.mean, rows["observation"].mean(0), atol=1e-4)
    after = cloning_error(agent, demos)
    assert after < 0.1 * before and after < 0.05, (before, after)  # ... and the actor now acts as the demonstrator
    assert abs(last - after) < 0.05  # the reported loss is the fit's


def test_cloning_is_seeded_and_checks_its_arguments():
    first, demos = agent_and_demos()
    second, _ = agent_and_demos()
    second.actor.load_state_dict(first.actor.state_dict())
    clone_demonstrations(first, demos, updates=20, batch_size=16, lr=1e-3, seed=3)
    clone_demonstrations(second, demos, updates=20, batch_size=16, lr=1e-3, seed=3)
    assert all(torch.equal(a, b) for a, b in zip(first.actor.parameters(), second.actor.parameters(), strict=True))
    with pytest.raises(ValueError, match="bc_pretrain_updates=-1 must be >= 0"):
        clone_demonstrations(first, demos, updates=-1, batch_size=16, lr=1e-3, seed=0)
    with pytest.raises(ValueError, match="needs demo episodes"):
        clone_demonstrations(first, demos[:0], updates=5, batch_size=16, lr=1e-3, seed=0)


def test_cloning_sized_in_passes_over_the_demo_rows():
    assert cloning_updates(10000, None, 200_000, 256) == 10000  # no passes: the updates as given
    assert cloning_updates(0, 12.8, 200_000, 256) == 10000  # stack's 2,000 episodes of 100 steps ...
    assert cloning_updates(0, 12.8, 100_000, 256) == 5000  # ... as often over 50-step episodes in half the steps
    assert cloning_updates(0, 1, 1000, 256) == 4  # rounded to whole batches
    with pytest.raises(ValueError, match="both size the cloning"):
        cloning_updates(100, 2.0, 1000, 256)
    for passes in (0, -1.0, True, "2"):
        with pytest.raises(ValueError, match="must be a number > 0"):
            cloning_updates(0, passes, 1000, 256)
