# @package _global_
# The one recipe on push from the drag recording, with the arm's response drawn per episode (its
# reach per action 0.7-1.3x per axis, the command's momentum 0-0.5) and the fingers' friction on the
# block (0.5-1.0: panda-gym's pair value to this project's), its demos made under the same draws.
# The drag, not the pick-up: panda-gym's push blocks the fingers closed (docs/RESULTS.md, "From
# the project's start").
defaults:
  - push_quick_retry_2k
  - _self_
demo:
  name: push_drag
  randomized: true  # the demos made under the same draws
  tracking:
    steer_drag: false  # the open-loop drag its records (and its variants') were made with
env:
  randomization:
    action_gain_scale: [0.7, 1.3]
    action_momentum: [0, 0.5]
    finger_cube_friction: [0.5, 1.0]
stop:
  max_env_steps: 100000
epochs: 13
name: push_quick_retry_2k_arm
