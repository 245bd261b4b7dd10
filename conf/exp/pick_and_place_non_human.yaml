# @package _global_
# Ablation: a scripted oracle episode as the single example
defaults:
  - override /env: pick_and_place
  - override /demo: non_human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
name: pick_and_place_non_human
