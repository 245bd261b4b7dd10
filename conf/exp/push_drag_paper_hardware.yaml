# @package _global_
# Push with the drag VR demo, trained under the paper_hardware domain randomisation
# (real blocks' friction, servo spreads, 0-2 steps of latency, perception noise):
# the sim-to-real arm beside push_drag (docs/RESULTS.md, "Sim to real").
defaults:
  - override /env: push
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
demo:
  name: push_drag
env:
  randomization: paper_hardware
name: push_drag_paper_hardware
