# @package _global_
# Stack on a 2-core budget, third candidate: stack_curriculum with twice the updates per env step,
# and LayerNorm in the critic, which is what lets the extra updates pay instead of overfitting
# the critic to a young buffer (Ball et al. 2023). Not the paper's method; an ablation row in
# docs/RESULTS.md (stack). stack_curriculum's critic loss grew from 0.03 to 1.7 over its first
# 20 epochs (its metrics.csv), with the targets moving after every update.
defaults:
  - stack_curriculum
  - _self_
algo:
  critic_layer_norm: true
scale:
  updates_per_cycle: 80  # the paper and small scales' 40, doubled
name: stack_curriculum_utd
