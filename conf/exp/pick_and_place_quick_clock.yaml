# @package _global_
# pick_and_place_quick with the episode clock in the observation (env.clock): the policy knows where in the
# episode it is, as the augmented demonstrations' time-indexed path does (docs/RESULTS.md, "Quick
# recipe"). Not the paper's method.
defaults:
  - pick_and_place_quick
  - _self_
env:
  clock: true
name: pick_and_place_quick_clock
