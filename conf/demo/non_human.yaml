# Ablation: the single example is a scripted oracle episode instead of a person's.
defaults:
  - human
  - _self_
source: non_human
