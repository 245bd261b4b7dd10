# @package _global_
# Stack with the demo buffer and pre-play
defaults:
  - override /env: stack
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
  - override /preplay: demo
  - override /tracking@preplay.tracking: paper  # the paper's path: its records stay reproducible
epochs: 300
name: stack_human_preplay
