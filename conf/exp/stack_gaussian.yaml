# @package _global_
# Stack on a 2-core budget, fourth candidate: stack_band_utd exploring by Gaussian noise alone,
# without the paper's 30% of uniformly random actions. A random gripper action moves the width
# target by up to 6 cm (0.06 m per unit), so about one step in seven loosens the grasp of a 4 cm
# block. With them stack_curriculum's last policy (epoch 39, 200 episodes) finished 0.00-0.03 of
# the episodes pre-played to steps 0-79, against 0.18-0.65 deterministically and 0.02-0.54 with the
# Gaussian noise alone (evaluate.py <run> --handover 20 --explore 0.2 0.3, docs/RESULTS.md, stack):
# its own episodes held almost no success to learn from, only the demo buffer's.
# One override from stack_band_utd: algo.random_action_share=0.3 is its ablation row.
defaults:
  - stack_band_utd
  - _self_
algo:
  random_action_share: 0.0
name: stack_gaussian
