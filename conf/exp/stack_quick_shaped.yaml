# @package _global_
# stack_quick with the actor cloned on the demo buffer before the first episode and a demo
# buffer made with every path option (docs/DEMOS.md, "Path options"): 0.80 of the stack
# attempts kept at the paper's noise instead of 0.62 (docs/BENCHMARKS.md, "Path options").
# Not the paper's method.
defaults:
  - stack_quick
  - _self_
algo:
  bc_pretrain_updates: 10000
demo:
  tracking:
    clearance: 0.07
    retarget: true
    contact_radius: 0.03
    arrive_tolerance: 0.005
name: stack_quick_shaped
