# @package _global_
# push_quick_transfer with the displacement command's momentum drawn too (up to 0.6 of the last
# step's command carried into the next, per axis), as pick_and_place_quick_transfer_momentum:
# panda-gym's arm keeps moving after a zero action and turns late (docs/ENVIRONMENTS.md, "The
# arm's response"); docs/RESULTS.md, "Trained for transfer".
defaults:
  - push_quick_transfer
  - _self_
env:
  randomization:
    preset: transfer
    action_momentum: [0.0, 0.6]
name: push_quick_transfer_momentum
