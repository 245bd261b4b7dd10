"""The evaluation's counts: success, and each block's share at its goal."""

import torch
from tensordict import TensorDict

from torchrl_demoaug.learner.evaluation import final_block_shares
from torchrl_demoaug.tasks import make_task


def test_each_blocks_share_at_its_goal_is_counted_apart():
    stack = make_task("stack")
    goals = torch.tensor([[0.0, 0.0, 0.02, 0.0, 0.0, 0.06]]).repeat(4, 1)
    blocks = goals.clone()
    blocks[1:, 3] += 0.05  # the top block 5 cm off in three of four worlds
    blocks[3, 0] += 0.039  # and the bottom one 3.9 cm off, inside the 4 cm, in the last
    last_step = TensorDict({"achieved_goal": blocks, "desired_goal": goals}, batch_size=[4])
    assert final_block_shares(stack, last_step) == [1.0, 0.25]
    assert int(stack.is_success(blocks, goals).sum()) == 1  # world 0 only


def test_success_by_handover_partitions_the_episodes_into_bands():
    from torchrl.envs import TransformedEnv

    from torchrl_demoaug.demos.oculus import load_shipped
    from torchrl_demoaug.envs import PandaEnv
    from torchrl_demoaug.learner.evaluation import success_by_handover
    from torchrl_demoaug.learner.preplay import PrePlay

    env = TransformedEnv(PandaEnv("push", num_worlds=32, seed=0), PrePlay(load_shipped("push_pickup"), 32, 50, share=1.0, seed=0))
    draws = []

    def still(td):  # holds the arm: whatever pre-play did stands
        draws.append(env.transform.preplay_steps.copy())
        return td.set("action", torch.zeros(td["observation"].shape[:-1] + (4,)))

    bands = success_by_handover(env, still, width=20)
    assert [(first, end) for first, end, _, _ in bands] == [(0, 20), (20, 40), (40, 60)]
    counts = [sum((draws[0] >= first) & (draws[0] < end)) for first, end, _, _ in bands]
    assert [count for _, _, count, _ in bands] == counts and sum(counts) == 32
    # Handed over after the follower has carried the cube to its goal, more end in success than before it lifts it.
    assert bands[2][3] > bands[0][3]


def test_exploration_scores_the_policy_as_it_acts_in_training():
    from torchrl_demoaug.envs import PandaEnv
    from torchrl_demoaug.learner.evaluation import _rollout
    from torchrl_demoaug.learner.exploration import GaussianAndRandomActions

    env = PandaEnv("push", num_worlds=8, seed=0)

    def still(td):
        return td.set("action", torch.zeros(td["observation"].shape[:-1] + (4,)))

    assert _rollout(env, still)["action"].abs().max() == 0  # deterministic: the policy's own actions
    assert _rollout(env, still, GaussianAndRandomActions(0.0, 0.0))["action"].abs().max() == 0
    noisy = _rollout(env, still, GaussianAndRandomActions(0.0, 1.0))["action"]
    assert noisy.abs().min() > 0 and noisy.abs().max() <= 1  # every action replaced by a uniform draw in [-1, 1]


def test_a_policy_that_never_moves_fails_with_that_reason():
    from tensordict.nn import TensorDictModule

    from torchrl_demoaug.envs import PandaEnv
    from torchrl_demoaug.learner.evaluation import evaluate_with_reasons

    env = PandaEnv("push", num_worlds=16, seed=0)
    still = TensorDictModule(lambda observation: torch.zeros(*observation.shape[:-1], 4), ["observation"], ["action"])
    success, report, by_place = evaluate_with_reasons(env, still)
    # The arm holds still above the table: every episode whose block starts away from its goal fails untouched.
    assert success < 0.25
    assert report.as_dict() == {"block never moved": round(16 * (1 - success))}
    assert by_place == ""  # where the top block started: stack's alone
    env.close()
    stack = PandaEnv("stack", num_worlds=32, seed=0)
    success, report, by_place = evaluate_with_reasons(stack, still)
    counts = [int(part.rsplit("(", 1)[1].rstrip(")")) for part in by_place.split(", ")]
    assert success == 0 and sum(counts) == 32 and by_place.startswith("away from the carry path 0.000")
    stack.close()


def test_an_evaluation_aside_leaves_the_next_evaluations_starts_alone():
    from torchrl_demoaug.envs import PandaEnv
    from torchrl_demoaug.learner.evaluation import _rollout, evaluate_aside

    def still(td):
        return td.set("action", torch.zeros(td["observation"].shape[:-1] + (4,)))

    plain, aside = PandaEnv("push", num_worlds=4, seed=5), PandaEnv("push", num_worlds=4, seed=5)
    expected = _rollout(plain, still)["observation"][:, 0]
    evaluate_aside(aside, still)
    assert torch.equal(_rollout(aside, still)["observation"][:, 0], expected)  # the same starts as without it
    assert not torch.equal(_rollout(aside, still)["observation"][:, 0], expected)  # and the stream runs on after
