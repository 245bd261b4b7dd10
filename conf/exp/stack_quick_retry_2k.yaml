# @package _global_
# Stack from the VR demo with the one recipe (conf/recipe/quick_retry_2k.yaml): the hard draws,
# the top block beside the bottom one or on its carry path, reach the buffer and are cloned from
# (docs/RESULTS.md, "Stack"). Not the paper's method.
defaults:
  - stack_human
  - /recipe: quick_retry_2k
  - _self_
buffer:
  max_agent_episodes: 10000  # the budget's 10,000 episodes of 100 steps
stop:
  max_env_steps: 1000000
epochs: 63
name: stack_quick_retry_2k
