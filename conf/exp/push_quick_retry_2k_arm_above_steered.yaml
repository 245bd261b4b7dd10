# @package _global_
# push_quick_retry_2k_arm_above with its drags steered (tracking.steer_drag): from the contact on,
# the demonstrations' fingertips rest on the block where it is and are led on towards the goal at
# 0.6 of a full step, set on it again where they slid off. The open-loop drag presses into the
# block at full speed: its cloned policy rests its hand on the block's top in panda-gym without
# dragging it, or hits it (docs/RESULTS.md, "Slower demonstrations").
defaults:
  - push_quick_retry_2k_arm_above
  - _self_
demo:
  tracking:
    steer_drag: true
name: push_quick_retry_2k_arm_above_steered
