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
