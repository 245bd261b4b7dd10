# @package _global_
# Stack with the VR demo buffer
defaults:
  - override /env: stack
  - override /demo: human
epochs: 300
name: stack_human
