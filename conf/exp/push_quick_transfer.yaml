# @package _global_
# push_quick from the drag recording, trained under the `transfer` randomisation
# (sim/randomization.py; see pick_and_place_quick_transfer). The drag, not the pick-up: panda-gym's
# push blocks the fingers closed, and a policy that learnt to lift the block cannot push it there.
defaults:
  - push_quick
  - _self_
demo:
  name: push_drag
  randomized: true  # the demos made under the same draws: they open closed fingers, keep up with a slow arm
env:
  randomization: transfer
stop:
  max_env_steps: 200000
epochs: 25
name: push_quick_transfer
