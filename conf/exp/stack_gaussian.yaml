# @package _global_
# Stack on a 2-core budget, fourth candidate: stack_band_utd exploring by Gaussian noise alone,
# without the paper's 30% of uniformly random actions. A random gripper action moves the width
# target by up to 6 cm (0.06 m per unit), so about one step in seven loosens the grasp of a 4 cm
# block: with them, stack_curriculum's last policy (epoch 39) finished 0.07 of the pre-played
# episodes instead of 0.55 deterministically, 0.04 instead of 0.70 of those handed over at steps
# 60-79 (the top block in the gripper); with the Gaussian noise alone 0.37 (probe of
# 2026-12-18, 200 episodes each). Its own episodes then hold successes to learn from, not only the
# demo buffer's. One override from stack_band_utd: algo.random_action_share=0.3 is its ablation row.
defaults:
  - stack_band_utd
  - _self_
algo:
  random_action_share: 0.0
name: stack_gaussian
