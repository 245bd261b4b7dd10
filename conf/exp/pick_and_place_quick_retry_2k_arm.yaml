# @package _global_
# The one recipe (pick_and_place_quick_retry_2k) with the arm's response drawn per episode: its
# reach per action (0.7-1.3x per axis) and the command's momentum (0-0.5 of the last step's carried
# on), its demos made under the same draws. What panda-gym's arm changes about a step
# (docs/ENVIRONMENTS.md, "The arm's response here and in panda-gym"), without `transfer`'s
# friction, latency and closed fingers at the start (docs/RESULTS.md, "Transfer").
defaults:
  - pick_and_place_quick_retry_2k
  - _self_
demo:
  randomized: true  # the demos made under the same draws: the hand catches up with a slower or faster arm
env:
  randomization:
    action_gain_scale: [0.7, 1.3]
    action_momentum: [0, 0.5]
stop:
  max_env_steps: 100000
epochs: 13
name: pick_and_place_quick_retry_2k_arm
