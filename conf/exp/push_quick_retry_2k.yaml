# @package _global_
# Push from the pick-up VR demo with the one recipe (conf/recipe/quick_retry_2k.yaml), stack's parts.
defaults:
  - push_pickup
  - /recipe: quick_retry_2k
  - _self_
buffer:
  max_agent_episodes: 4000
stop:
  max_env_steps: 100000
epochs: 13
name: push_quick_retry_2k
