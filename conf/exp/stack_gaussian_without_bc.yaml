# @package _global_
# stack_gaussian's ablation row: without the Q-filtered behaviour-cloning loss on demo rows.
defaults:
  - stack_gaussian
  - _self_
algo:
  bc_weight: 0.0
name: stack_gaussian_without_bc
