# @package _global_
# Push, DDPG + HER (paper fig. push_human_v_base)
defaults:
  - override /env: push
name: push_baseline
