# @package _global_
# push_quick_retry_2k_arm with its demonstrations landing from above: where the drag's path comes
# down onto the block, the hand is held over the block's top until it is above it
# (tracking.land_from_above). An arm that goes down faster than across (panda-gym's) otherwise
# reaches the block's height beside it and knocks it away (docs/RESULTS.md, "Transfer").
defaults:
  - push_quick_retry_2k_arm
  - _self_
demo:
  tracking:
    land_from_above: true
name: push_quick_retry_2k_arm_above
