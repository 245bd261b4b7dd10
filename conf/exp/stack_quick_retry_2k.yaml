# @package _global_
# stack_quick_retry with twice the demo buffer (2,000 augmented episodes): more of the hard draws,
# the top block beside the bottom one or on its carry path, to clone from; about 3 more minutes of
# augmentation (docs/RESULTS.md, "Stack"). Not the paper's method.
defaults:
  - stack_quick_retry
  - _self_
demo:
  n_episodes: 2000
buffer:
  max_demo_episodes: 2000
name: stack_quick_retry_2k
