# @package _global_
# pick_and_place_quick_retry_2k_arm_early_any_start_above with its demonstrations opening the
# fingers at once (tracking.open_at_once; docs/RESULTS.md, "Opening at once").
defaults:
  - pick_and_place_quick_retry_2k_arm_early_any_start_above
  - _self_
demo:
  tracking:
    open_at_once: true
name: pick_and_place_quick_retry_2k_arm_early_any_start_above_open
