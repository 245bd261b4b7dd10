# @package _global_
# Push with the pick-up VR demo in 25% of every batch
defaults:
  - override /env: push
  - override /demo: human
demo:
  name: push_pickup
name: push_pickup
