# @package _global_
# stack_quick_clock with every failed draw of the augmentation tried twice more (demo.retries):
# the buffer keeps 0.92 of the task's draws instead of 0.80, the hard ones (the top block beside
# the bottom block or on its path) included (docs/BENCHMARKS.md, "Retried draws"). Not the paper's method.
defaults:
  - stack_quick_clock
  - _self_
demo:
  retries: 2
name: stack_quick_retry
