# @package _global_
# Stack with pre-play, no demo buffer
defaults:
  - override /env: stack
  - override /preplay: demo
  - override /tracking@preplay.tracking: paper  # the paper's path: its records stay reproducible
epochs: 300
name: stack_preplay
