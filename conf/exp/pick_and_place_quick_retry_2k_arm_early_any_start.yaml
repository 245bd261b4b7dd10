# @package _global_
# pick_and_place_quick_retry_2k_arm_early with the fingers' opening at the episode start drawn too
# (0-8 cm: closed as panda-gym resets them, open as this project's env and the hardware's reset
# leave them), its demos made under the same draws, so they show the fingers opening before the
# grasp (docs/RESULTS.md, "Transfer").
defaults:
  - pick_and_place_quick_retry_2k_arm_early
  - _self_
env:
  randomization:
    start_gripper_width: [0, 0.08]
name: pick_and_place_quick_retry_2k_arm_early_any_start
