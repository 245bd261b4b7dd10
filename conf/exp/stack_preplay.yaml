# @package _global_
# Stack with pre-play, no demo buffer
defaults:
  - override /env: stack
  - override /preplay: demo
epochs: 300
name: stack_preplay
