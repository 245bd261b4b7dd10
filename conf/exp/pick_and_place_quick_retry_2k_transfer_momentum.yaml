# @package _global_
# The one recipe (pick_and_place_quick_retry_2k) trained and augmented under the `transfer`
# randomisation with the command's momentum drawn too, for a policy that also works in panda-gym
# (docs/RESULTS.md, "Transfer"); the randomised evaluations seldom reach the stop rule, so the
# budget is 300 k env steps.
defaults:
  - pick_and_place_quick_retry_2k
  - _self_
demo:
  randomized: true  # the demos made under the same draws: they open closed fingers, keep up with a slow arm
  tracking:
    position_gain: 10.0  # the gain its record ran at (the one recipe's before it took every option's 20)
env:
  randomization:
    preset: transfer
    action_momentum: [0, 0.6]
stop:
  max_env_steps: 300000
epochs: 38
name: pick_and_place_quick_retry_2k_transfer_momentum
