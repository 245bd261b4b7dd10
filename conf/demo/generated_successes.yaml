# Ablation: no demonstration; the agent's own successes are augmented into the demo storage.
defaults:
  - human
  - _self_
source: generated_successes
per_success: 8         # augmented episodes made from each successful agent episode
num_worlds: 16
