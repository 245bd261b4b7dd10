# @package _global_
# Push with the drag VR demo
defaults:
  - override /env: push
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
demo:
  name: push_drag
name: push_drag
