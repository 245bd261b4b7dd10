# The human buffer: a VR recording augmented into n_episodes successful episodes, followed with
# every path option (conf/tracking/every_option.yaml; the paper presets pin tracking/paper.yaml).
defaults:
  - /tracking@tracking: every_option
  - _self_
source: human
name: ${env.task}      # a shipped recording (push_pickup, push_drag, pick_and_place, stack) or a demo file
buffer: null           # or a buffer written by scripts/augment_demo.py (skips generation)
n_episodes: 5000       # the paper code's pick-and-place buffer held 5,000
num_worlds: 64
share: 0.25
retries: 0             # a failed draw of starts and goals is tried again (new noise) this many times: hard draws reach the buffer
randomized: false      # true: augment under env.randomization (the demos then show each world's reach and finger start)
noise:                 # drawn per episode; process: authors (the paper code's) or euler (torchrl_demoaug/demos/noise.py)
  sigma: [0.0, 0.3]
  theta: [0.1, 0.5]
  process: authors
