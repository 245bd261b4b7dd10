# @package _global_
# Push with the pick-up VR demo in 25% of every batch
defaults:
  - override /env: push
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
demo:
  name: push_pickup
name: push_pickup
