# @package _global_
# pick_and_place_quick trained under the `transfer` randomisation (sim/randomization.py): the reach
# per action, the servos' stiffness and damping, a step of latency, the fingers' opening at the start
# and friction drawn per episode, for a policy that also works in panda-gym and on the hardware twin
# (docs/RESULTS.md, "Transfer"). Its evaluations are randomised too, so the budget is twice the
# quick preset's.
defaults:
  - pick_and_place_quick
  - _self_
demo:
  randomized: true  # the demos made under the same draws: they open closed fingers, keep up with a slow arm
env:
  randomization: transfer
stop:
  max_env_steps: 300000
epochs: 38
name: pick_and_place_quick_transfer
