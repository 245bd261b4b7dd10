# @package _global_
# Pick-and-place with the VR demo, no HER
defaults:
  - override /env: pick_and_place
  - override /demo: human
  - override /buffer: no_her
