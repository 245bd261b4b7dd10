# @package _global_
# pick_and_place_quick_retry_2k_arm_early_any_start with its demonstrations landing from above: where
# the path comes down to the block, the hand is held over the block's top until it is above where it
# comes down (tracking.land_from_above). An arm that goes down faster than across (panda-gym's, 1.5x
# along z and 0.8x along x) otherwise reaches the block's height beside it (docs/RESULTS.md, "Transfer").
defaults:
  - pick_and_place_quick_retry_2k_arm_early_any_start
  - _self_
demo:
  tracking:
    land_from_above: true
name: pick_and_place_quick_retry_2k_arm_early_any_start_above
