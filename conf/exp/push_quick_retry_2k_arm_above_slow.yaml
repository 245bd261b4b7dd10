# @package _global_
# push_quick_retry_2k_arm_above with slower demonstrations: their displacement command clipped to
# half a full step per axis (tracking.max_action). A full-speed demonstration hits the block hard,
# and a policy cloned from it drives an arm that carries on after a full step (panda-gym's) past
# where it meant to stop, onto the block (docs/RESULTS.md, "Slower demonstrations").
defaults:
  - push_quick_retry_2k_arm_above
  - _self_
demo:
  tracking:
    max_action: 0.5
name: push_quick_retry_2k_arm_above_slow
