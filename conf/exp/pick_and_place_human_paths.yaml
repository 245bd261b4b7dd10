# @package _global_
# pick_and_place_human (the paper's method, the paper's epoch) with a better demo buffer: every
# path option of the augmentation and failed draws tried twice more. Only the buffer differs, so
# its records beside pick_and_place_human's show what the buffer buys in learning
# (docs/RESULTS.md, "What a better buffer buys"; the buffers' success shares: docs/BENCHMARKS.md,
# "Path options" and "Retried draws").
defaults:
  - pick_and_place_human
  - _self_
demo:
  retries: 2
  tracking:
    position_gain: 20.0    # 0.934 of the attempts kept instead of 0.859
    contact_radius: 0.03
    arrive_tolerance: 0.005
name: pick_and_place_human_paths
