"""The update rule every algorithm shares: which loss terms one update optimises."""

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from tests.test_replay import _buffer
from torchrl_demoaug.envs import PandaEnv
from torchrl_demoaug.learner.agent import make_agent
from torchrl_demoaug.learner.factories import make_loss
from torchrl_demoaug.learner.loss import cloning_weight, moves_targets, total_loss, update_losses, updates_actor

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def _learner(algo: str, *overrides: str):
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose("train", overrides=["env=push", f"algo={algo}", *overrides])
    env = PandaEnv("push", num_worlds=1, seed=0)
    agent = make_agent(19, 3, 4, cfg.algo)
    loss, _, optimizer = make_loss(cfg, agent, env)
    return cfg, agent, loss, optimizer


def _one_update(agent, loss, optimizer, update_index, policy_delay):
    batch = agent.normalizer(_buffer(batch_size=64).sample())
    losses = update_losses(loss, batch, updates_actor(update_index, policy_delay))
    optimizer.zero_grad()
    total_loss(losses).backward()
    optimizer.step()
    return losses


def _snapshot(params):
    return [p.detach().clone() for p in params.values(True, True)]


def _changed(before, params):
    return any(not torch.equal(b, p) for b, p in zip(before, params.values(True, True)))


def test_td3_updates_its_actor_every_second_update_and_its_critic_every_update():
    cfg, agent, loss, optimizer = _learner("td3")
    assert cfg.algo.policy_delay == 2
    for update_index, actor_moves in [(0, True), (1, False), (2, True), (3, False)]:
        actor, critic = _snapshot(loss.actor_network_params), _snapshot(loss.qvalue_network_params)
        losses = _one_update(agent, loss, optimizer, update_index, cfg.algo.policy_delay)
        assert _changed(actor, loss.actor_network_params) == actor_moves, update_index
        assert ("loss_actor" in losses) == actor_moves  # not even computed when unused
        assert _changed(critic, loss.qvalue_network_params), update_index


def test_ddpg_updates_its_actor_every_update():
    cfg, agent, loss, optimizer = _learner("ddpg")
    assert "policy_delay" not in cfg.algo
    for update_index in range(3):
        actor = _snapshot(loss.actor_network_params)
        _one_update(agent, loss, optimizer, update_index, 1)
        assert _changed(actor, loss.actor_network_params)


def test_policy_delay_below_one_is_refused():
    with pytest.raises(ValueError, match="policy_delay must be >= 1"):
        updates_actor(0, 0)


def test_q_filtered_cloning_pulls_the_actor_to_the_demo_actions_it_rates_higher():
    _, agent, loss, optimizer = _learner("ddpg")
    assert loss.bc_weight == 0.0
    loss.bc_weight, loss.action_l2 = 50.0, 0.0
    batch = agent.normalizer(_buffer(demo_share=1.0, batch_size=128).sample())
    first = update_losses(loss, batch)
    assert 0.0 < first["bc_accepted"] < 1.0  # an untrained critic prefers some demo actions, not all
    for _ in range(30):
        last = update_losses(loss, batch)
        optimizer.zero_grad()
        total_loss(last).backward()
        optimizer.step()
    assert last["bc_loss"] < 0.5 * first["bc_loss"]
    loss.bc_weight = 0.0
    assert "bc_loss" not in update_losses(loss, batch)


@pytest.mark.parametrize("q_filter", [True, False])
def test_the_cloning_term_is_the_squared_action_error_over_the_demo_rows_the_filter_passes(q_filter):
    _, agent, loss, _ = _learner("ddpg", f"algo.bc_q_filter={str(q_filter).lower()}")
    loss.bc_weight = 1.0
    batch = agent.normalizer(_buffer(demo_share=0.5, batch_size=256).sample())
    demo = batch["from_demo"].reshape(-1)
    rows = batch[demo]
    with torch.no_grad():  # the same critic and actor by hand: Q of the demo action against Q of the policy's
        demo_q = agent.critic(rows.clone())["state_action_value"].squeeze(-1)
        policy_td = agent.actor(rows.clone())
        policy_action = policy_td["action"].clone()
        policy_q = agent.critic(policy_td)["state_action_value"].squeeze(-1)
    passed = demo_q > policy_q if q_filter else torch.ones_like(demo_q, dtype=torch.bool)
    assert 0 < int((demo_q > policy_q).sum()) < demo.sum()  # both kinds of row are in the batch
    expected = ((policy_action - rows["action"]).pow(2).sum(-1) * passed).mean()
    out = update_losses(loss, batch)
    torch.testing.assert_close(out["bc_loss"], expected)
    torch.testing.assert_close(out["bc_accepted"], passed.float().mean())


@pytest.mark.parametrize("algo", ["ddpg", "td3", "sac"])
def test_the_layer_normalised_critic_normalises_every_hidden_layer_and_trains(algo):
    cfg, agent, loss, optimizer = _learner(algo, "algo.critic_layer_norm=true")
    norms = [m for m in agent.critic.modules() if isinstance(m, torch.nn.LayerNorm)]
    assert [m.normalized_shape for m in norms] == [(width,) for width in cfg.algo.hidden]
    critic_params = loss.value_network_params if algo == "ddpg" else loss.qvalue_network_params
    critic = _snapshot(critic_params)
    _one_update(agent, loss, optimizer, 0, 1)
    assert _changed(critic, critic_params)
    _, plain, _, _ = _learner(algo)
    assert not any(isinstance(m, torch.nn.LayerNorm) for m in plain.critic.modules())


def test_a_policy_saved_before_the_critic_option_existed_still_loads():
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.checkpoint import policy_from_state

    cfg, agent, _, _ = _learner("ddpg")
    config = OmegaConf.to_container(cfg)
    del config["algo"]["critic_layer_norm"]  # as in every run saved before it
    state = {"actor": agent.actor.state_dict(), "normalizer": agent.normalizer.state_dict(),
             "dims": {"obs": 19, "goal": 3, "action": 4}, "config": config}
    policy = policy_from_state(state)
    batch = _buffer(batch_size=8).sample()
    assert torch.equal(policy(batch.clone())["action"], agent.policy(batch.clone())["action"])


def test_the_cloning_weight_is_constant_or_halves_every_half_life():
    assert cloning_weight(100.0, None, 10**6) == 100.0
    assert [cloning_weight(100.0, 40_000, steps) for steps in (0, 40_000, 80_000, 20_000)] == pytest.approx(
        [100.0, 50.0, 25.0, 100 / 2**0.5])
    with pytest.raises(ValueError, match="bc_half_life_env_steps must be > 0 or null, got 0"):
        cloning_weight(100.0, 0, 0)


def test_the_targets_move_once_per_cycle_by_default_or_every_n_updates():
    cycle = 40  # updates per cycle; update indices count on across cycles
    assert [i for i in range(3 * cycle) if moves_targets(i, cycle)] == [39, 79, 119]  # after each cycle's last
    assert [i for i in range(12) if moves_targets(i, 4)] == [3, 7, 11]
    assert all(moves_targets(i, 1) for i in range(5))


@pytest.mark.parametrize("target_bias", [5.0, -3.0, -100.0])
def test_the_critic_target_is_the_clipped_one_step_return_of_the_target_networks(target_bias):
    """y = clamp(r + gamma * (1 - terminated) * Q'(s', pi'(s')), -1/(1-gamma), 0), by the target networks:
    after one update the online networks have moved and the targets have not. The target critic's output is
    shifted so that the clip's top (bias 5: every backed-up y clipped to 0), its inside (-3) and its floor (-100)
    each hold."""
    cfg, agent, loss, optimizer = _learner("ddpg")
    gamma = cfg.algo.gamma
    targets = _snapshot(loss.target_value_network_params), _snapshot(loss.target_actor_network_params)
    _one_update(agent, loss, optimizer, 0, 1)  # the online networks move away from the targets ...
    assert not _changed(targets[0], loss.target_value_network_params)  # ... which are networks of their own
    assert not _changed(targets[1], loss.target_actor_network_params)
    assert _changed(targets[0], loss.value_network_params) and _changed(targets[1], loss.actor_network_params)
    loss.target_value_network_params["module", "net", "6", "bias"].data.fill_(target_bias)
    batch = agent.normalizer(_buffer(batch_size=64).sample())
    batch["next", "terminated"][:5] = True  # a terminated row backs up nothing
    with torch.no_grad():
        following = batch["next"].select("observation_norm", "goal_norm").clone()
        with loss.target_actor_network_params.to_module(loss.actor_network):
            following = loss.actor_network(following)
        with loss.target_value_network_params.to_module(loss.value_network):
            next_q = loss.value_network(following)["state_action_value"]
        reward, terminated = batch["next", "reward"], batch["next", "terminated"].float()
        expected = (reward + gamma * (1 - terminated) * next_q).clamp(-1 / (1 - gamma), 0.0)
    _, metadata = loss.loss_value(batch)
    torch.testing.assert_close(metadata["target_value"].reshape(-1), expected.reshape(-1))
    backed_up = expected[5:]  # the rows that did not terminate
    assert {5.0: (backed_up == 0).all(), -100.0: (backed_up == -1 / (1 - gamma)).all(),
            -3.0: ((backed_up < 0) & (backed_up > -1 / (1 - gamma))).all()}[target_bias]


def test_the_actor_loss_is_minus_q_plus_the_action_penalty_plus_the_cloning_term():
    """loss_actor = -mean Q(s, pi(s)) + action_l2 * mean(pi(s)^2) + bc_weight * cloning, with Q by the online
    critic (its parameters detached), over the batch's rows; cloning over its demo rows only."""
    _, agent, loss, _ = _learner("ddpg", "algo.bc_q_filter=false")
    loss.bc_weight, loss.action_l2 = 3.0, 0.5
    batch = agent.normalizer(_buffer(demo_share=0.5, batch_size=128).sample())
    demo = batch["from_demo"].reshape(-1)
    with torch.no_grad():
        acted = agent.actor(batch.select("observation_norm", "goal_norm").clone())
        q = agent.critic(acted.clone())["state_action_value"].squeeze(-1)
        action = acted["action"]
        cloning = (action[demo] - batch["action"][demo]).pow(2).sum(-1).mean()
        expected = -q.mean() + 0.5 * action.pow(2).mean() + 3.0 * cloning
    value, metadata = loss.loss_actor(batch)
    torch.testing.assert_close(value, expected)
    torch.testing.assert_close(metadata["action_l2"], action.pow(2).mean())
    value.backward()
    assert all(p.grad is None or not p.grad.any() for p in agent.critic.parameters())  # the critic stays put


def test_a_half_life_of_one_env_step_halves_the_weight_every_step():
    assert cloning_weight(100.0, 1, 1) == pytest.approx(50.0)
    assert cloning_weight(100.0, 0.5, 1) == pytest.approx(25.0)
    with pytest.raises(ValueError, match="got -1"):
        cloning_weight(100.0, -1, 0)


def test_an_update_steps_the_critic_alone_when_the_actor_waits():
    from torchrl_demoaug.learner.loss import update

    _, agent, loss, optimizer = _learner("td3")
    batch = agent.normalizer(_buffer(batch_size=64).sample())
    actor, critic = _snapshot(loss.actor_network_params), _snapshot(loss.qvalue_network_params)
    losses = update(loss, optimizer, batch, update_actor=False)
    assert not _changed(actor, loss.actor_network_params) and _changed(critic, loss.qvalue_network_params)
    assert "loss_qvalue" in losses and "loss_actor" not in losses
    assert not losses["loss_qvalue"].requires_grad  # detached: the caller keeps no graph alive
    update(loss, optimizer, batch)  # by default an update moves the actor too ...
    assert _changed(actor, loss.actor_network_params)
    assert all(updates_actor(i) for i in range(3))  # ... and every update moves it (no policy delay)


def test_the_losss_defaults_are_the_paper_codes_and_it_refuses_what_it_cannot_do():
    from torchrl.objectives import ValueEstimators

    from torchrl_demoaug.learner.loss import DDPGHERLoss
    from torchrl_demoaug.learner.networks import make_actor, make_critic

    loss = DDPGHERLoss(make_actor(19, 3, 4), make_critic(19, 3, 4), gamma=0.9)
    assert (loss.clip_target, loss.bc_weight, loss.bc_q_filter, loss.action_l2) == (True, 0.0, True, 1.0)
    assert loss._value_estimator.low == pytest.approx(-10.0) and loss._value_estimator.high == 0.0  # -1/(1-gamma)
    loss.make_value_estimator()  # as torchrl calls it: the paper code's gamma
    assert loss._value_estimator.low == pytest.approx(-50.0)
    with pytest.raises(ValueError, match="^DDPGHERLoss uses a one-step \\(TD0\\) target, got "):
        loss.make_value_estimator(ValueEstimators.GAE)
    with pytest.raises(ValueError, match="^algo.bc_weight must be >= 0, got -1.0$"):
        DDPGHERLoss(make_actor(19, 3, 4), make_critic(19, 3, 4), bc_weight=-1.0)


def test_an_unclipped_target_backs_up_returns_outside_the_rewards_range():
    """algo.clip_target=false: y = r + gamma * Q'(s', pi'(s')) as it is, above 0 when the target critic says so."""
    _, agent, loss, _ = _learner("ddpg", "algo.clip_target=false")
    assert loss._value_estimator.low == -float("inf") and loss._value_estimator.high == float("inf")
    loss.target_value_network_params["module", "net", "6", "bias"].data.fill_(5.0)
    batch = agent.normalizer(_buffer(batch_size=64).sample())
    _, metadata = loss.loss_value(batch)
    assert (metadata["target_value"] > 0).any()  # clipped, every one of them would be <= 0


def test_a_critic_only_update_names_its_loss_as_the_full_update_does():
    """DDPG's critic-only terms carry the key of its full update's critic term, without the per-sample
    TD errors; a loss with no critic-only update is refused with the way out."""
    _, agent, loss, _ = _learner("ddpg")
    batch = agent.normalizer(_buffer(batch_size=64).sample())
    critic_only, full = update_losses(loss, batch, update_actor=False), update_losses(loss, batch)
    assert set(critic_only.keys()) == set(full.keys()) - {"loss_actor", "action_l2", "td_error"}
    assert critic_only.batch_size == torch.Size([])
    torch.testing.assert_close(critic_only["loss_value"], full["loss_value"])
    _, sac_agent, sac_loss, _ = _learner("sac")
    with pytest.raises(TypeError, match="^SACLoss has no critic-only update; use algo.policy_delay=1$"):
        update_losses(sac_loss, sac_agent.normalizer(_buffer(batch_size=64).sample()), update_actor=False)
