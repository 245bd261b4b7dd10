# @package _global_
# Stack with demo buffer and pre-play, no HER (the paper's best stack result)
defaults:
  - override /env: stack
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
  - override /preplay: demo
  - override /tracking@preplay.tracking: paper  # the paper's path: its records stay reproducible
  - override /buffer: no_her
epochs: 300
name: stack_human_preplay_no_her
