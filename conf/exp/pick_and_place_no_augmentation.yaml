# @package _global_
# Ablation: only the recorded trajectory in the demo storage
defaults:
  - override /env: pick_and_place
  - override /demo: no_augmentation
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
name: pick_and_place_no_augmentation
