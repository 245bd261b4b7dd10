# @package _global_
# Stack with the VR demo buffer
defaults:
  - override /env: stack
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
epochs: 300
name: stack_human
