# @package _global_
# Ablation: the agent's own successes, augmented
defaults:
  - override /env: pick_and_place
  - override /demo: generated_successes
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
name: pick_and_place_generated_successes
