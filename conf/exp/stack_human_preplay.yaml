# @package _global_
# Stack with the demo buffer and pre-play
defaults:
  - override /env: stack
  - override /demo: human
  - override /preplay: demo
epochs: 300
name: stack_human_preplay
