# @package _global_
# Pick-and-place with the VR demo (paper fig. ablation)
defaults:
  - override /env: pick_and_place
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
name: pick_and_place_human
