# @package _global_
# Stack, DDPG + HER (fails in the paper)
defaults:
  - override /env: stack
epochs: 300
name: stack_baseline
