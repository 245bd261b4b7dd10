# @package _global_
# push_quick_retry_2k_arm_above_steered_pressed with its demos at most half a full step per axis
# (tracking.max_action), as push_quick_retry_2k_arm_above_slow's: in panda-gym the pressed policy's
# hand comes down beside the block at full speed, past the height it was sent to, and loses the
# steps it needs to go round (docs/RESULTS.md, "Steered drags").
defaults:
  - push_quick_retry_2k_arm_above_steered_pressed
  - _self_
demo:
  tracking:
    max_action: 0.5
name: push_quick_retry_2k_arm_above_steered_pressed_slow
