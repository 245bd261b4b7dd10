# @package _global_
# push_quick_retry_2k_arm_above_slow with the fingers' friction on the block drawn around
# panda-gym's pair value (0.45-0.55, PyBullet's 1.0 x 0.5; the parent draws 0.5-1.0). The drag pulls
# the block by friction under a pressing hand: where the pair is half this project's, a hand that
# rests as lightly as at 1.0 slides over the block's top without taking it along, and only the
# demos that press hard enough succeed under these draws (docs/RESULTS.md, "Friction as in PyBullet").
defaults:
  - push_quick_retry_2k_arm_above_slow
  - _self_
env:
  randomization:
    finger_cube_friction: [0.45, 0.55]
name: push_quick_retry_2k_arm_above_slow_pybullet_friction
