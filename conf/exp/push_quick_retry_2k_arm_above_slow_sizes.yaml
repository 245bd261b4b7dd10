# @package _global_
# push_quick_retry_2k_arm_above_slow with the blocks' edge drawn too (0.85-1.15x, one draw per
# episode; its demos under the same draws). The drag presses the closed fingers on the block's top:
# a policy that learnt one block's height waits for it where the top lies higher or lower, as in
# panda-gym, whose hand rests on the block elsewhere than this one's (docs/RESULTS.md, "Slower
# demonstrations").
defaults:
  - push_quick_retry_2k_arm_above_slow
  - _self_
env:
  randomization:
    cube_size_scale: [0.85, 1.15]
name: push_quick_retry_2k_arm_above_slow_sizes
