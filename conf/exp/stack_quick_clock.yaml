# @package _global_
# stack_quick_shaped with the episode clock in the observation (env.clock): the augmented
# demonstrations follow a time-indexed path, and a policy cloned from them without the clock
# succeeds in 0.14-0.32 of its episodes, with it in 0.77-0.79 (docs/RESULTS.md, "Stack").
# Not the paper's method.
defaults:
  - stack_quick_shaped
  - _self_
env:
  clock: true
name: stack_quick_clock
