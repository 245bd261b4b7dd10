# @package _global_
# stack_quick with pre-play as a reverse curriculum (Salimans and Chen 2018; stack_curriculum's
# settings, band included): half of the episodes follow a generated trajectory for their first
# n steps, n first drawn from the last fifth of the episode, then moved back as the policy
# finishes from there. Not the paper's method; stack_quick is its ablation row.
defaults:
  - stack_quick
  - override /preplay: demo
  - override /tracking@preplay.tracking: paper  # the paper's path: its records stay reproducible
  - _self_
preplay:
  tracking:
    position_gain: 20.0  # the pre-played steps follow as the buffer's episodes do
  curriculum:
    start: 0.8
    step: 0.1
    success: 0.5
    band: 0.1
name: stack_quick_preplay
