# @package _global_
# pick_and_place_quick_retry_2k_arm with its demonstrations arriving early: the recording played
# over the first 70% of the episode's steps, the placed block held at its goal for the rest
# (tracking.path_share). Stretched over the whole episode, a cloned policy reaches the goal in its
# last steps and an arm slower than this one leaves it short (docs/RESULTS.md, "Transfer").
defaults:
  - pick_and_place_quick_retry_2k_arm
  - _self_
demo:
  tracking:
    path_share: 0.7
name: pick_and_place_quick_retry_2k_arm_early
