# @package _global_
# stack_gaussian's ablation row: the paper's 40 updates per cycle with a plain critic, not
# 80 with LayerNorm.
defaults:
  - stack_gaussian
  - _self_
algo:
  critic_layer_norm: false
scale:
  updates_per_cycle: 40
name: stack_gaussian_without_utd
