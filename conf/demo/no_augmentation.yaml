# Ablation: the demo storage holds only the recorded trajectory itself (one episode).
defaults:
  - human
  - _self_
source: no_augmentation
