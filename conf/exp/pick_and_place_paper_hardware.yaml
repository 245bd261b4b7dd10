# @package _global_
# Pick-and-place with the VR demo, trained under the paper_hardware domain randomisation
# (real blocks' friction, servo spreads, 0-2 steps of latency, perception noise):
# the sim-to-real arm beside pick_and_place_human (docs/RESULTS.md, "Sim to real").
defaults:
  - override /env: pick_and_place
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
env:
  randomization: paper_hardware
name: pick_and_place_paper_hardware
