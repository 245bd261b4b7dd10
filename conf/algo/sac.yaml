# SAC (torchrl's SACLoss, a tanh-Gaussian actor that explores by sampling) with
# the same buffer and normalisation: the paper's future work.
defaults:
  - _shared
  - _self_
name: sac
alpha_init: 0.2
lr_alpha: 0.0003
