# @package _global_
# stack_quick_shaped with the episode clock in the observation (env.clock): the augmented
# demonstrations follow a time-indexed path, which a policy cloned from them follows only if it
# knows where in the episode it is (first evaluations after the cloning 0.84-0.89, against
# 0.19-0.29 without the clock; docs/RESULTS.md, "Stack"). Not the paper's method.
defaults:
  - stack_quick_shaped
  - _self_
env:
  clock: true
name: stack_quick_clock
