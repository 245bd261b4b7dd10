# @package _global_
# Push with the drag demo, no HER (paper fig. push_pick_her)
defaults:
  - override /env: push
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
  - override /buffer: no_her
demo:
  name: push_drag
name: push_drag_no_her
