# @package _global_
# push_quick_retry_2k_arm_above_steered with the steered drag's fingertips pressed 5 mm into the
# block's top (tracking.drag_height) instead of resting 4 mm over it: in panda-gym the cloned policy
# of the lighter drag slides its fingers over the block without taking it along (docs/RESULTS.md,
# "Steered drags").
defaults:
  - push_quick_retry_2k_arm_above_steered
  - _self_
demo:
  tracking:
    drag_height: -0.005
name: push_quick_retry_2k_arm_above_steered_pressed
