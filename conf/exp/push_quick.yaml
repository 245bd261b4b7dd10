# @package _global_
# Push from the pick-up VR demo with the quick recipe (conf/recipe/quick.yaml).
defaults:
  - push_pickup
  - /recipe: quick
  - _self_
buffer:
  max_agent_episodes: 4000
stop:
  max_env_steps: 100000
epochs: 13
name: push_quick
