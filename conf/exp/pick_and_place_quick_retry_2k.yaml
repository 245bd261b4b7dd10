# @package _global_
# Pick-and-place from the VR demo with the one recipe (conf/recipe/quick_retry_2k.yaml), stack's parts.
defaults:
  - pick_and_place_human
  - /recipe: quick_retry_2k
  - _self_
buffer:
  max_agent_episodes: 4000  # the budget's 3,000 episodes fit: checkpoints stay small
stop:
  max_env_steps: 150000
epochs: 19
name: pick_and_place_quick_retry_2k
