# @package _global_
# Push with the drag VR demo
defaults:
  - override /env: push
  - override /demo: human
demo:
  name: push_drag
name: push_drag
