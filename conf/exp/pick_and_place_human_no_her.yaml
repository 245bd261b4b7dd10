# @package _global_
# Pick-and-place with the VR demo, no HER
defaults:
  - override /env: pick_and_place
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
  - override /buffer: no_her
name: pick_and_place_human_no_her
