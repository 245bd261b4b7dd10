# @package _global_
# stack_gaussian's ablation row: pre-play without the reverse curriculum, the paper's
# n ~ U{0..T-1} throughout (the demo tracking's gain of 20 is kept).
defaults:
  - stack_gaussian
  - _self_
preplay:
  curriculum: null
name: stack_gaussian_without_curriculum
