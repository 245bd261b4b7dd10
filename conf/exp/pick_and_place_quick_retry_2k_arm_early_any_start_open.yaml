# @package _global_
# pick_and_place_quick_retry_2k_arm_early_any_start with its demonstrations opening the fingers at
# once (tracking.open_at_once): from a closed start the gain on the width error opens them over
# three or four steps, and a policy cloned from it comes down on the block with them half open
# in an arm that goes down faster than this one (panda-gym's; docs/RESULTS.md, "Opening at once").
defaults:
  - pick_and_place_quick_retry_2k_arm_early_any_start
  - _self_
demo:
  tracking:
    open_at_once: true
name: pick_and_place_quick_retry_2k_arm_early_any_start_open
