# @package _global_
# stack_gaussian's ablation row: the curriculum's floor judged on all later hand-overs,
# not on the band just above it.
defaults:
  - stack_gaussian
  - _self_
preplay:
  curriculum:
    band: null
name: stack_gaussian_without_band
