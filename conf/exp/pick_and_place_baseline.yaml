# @package _global_
# Pick-and-place, DDPG + HER
defaults:
  - override /env: pick_and_place
name: pick_and_place_baseline
