# @package _global_
# Ablation: a scripted oracle episode as the single example
defaults:
  - override /env: pick_and_place
  - override /demo: non_human
name: pick_and_place_non_human
