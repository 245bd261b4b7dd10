# @package _global_
# Stack from the VR demo with the quick recipe (conf/recipe/quick.yaml).
defaults:
  - stack_human
  - /recipe: quick
  - _self_
demo:
  tracking:
    position_gain: 20.0  # keeps 0.62-0.66 of the stack attempts instead of 0.50 (docs/BENCHMARKS.md)
buffer:
  max_agent_episodes: 10000  # the budget's 10,000 episodes of 100 steps
stop:
  max_env_steps: 1000000
epochs: 63
name: stack_quick
