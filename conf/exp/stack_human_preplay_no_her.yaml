# @package _global_
# Stack with demo buffer and pre-play, no HER (the paper's best stack result)
defaults:
  - override /env: stack
  - override /demo: human
  - override /preplay: demo
  - override /buffer: no_her
epochs: 300
name: stack_human_preplay_no_her
