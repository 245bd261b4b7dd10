# Ablation: the single example is a policy's episode instead of a person's.
defaults:
  - human
  - _self_
source: non_human
# A training run whose deterministic actor makes the example (the paper's non-human
# buffer was "created by trained agent"), or null for the scripted oracle.
policy_run: null
