# @package _global_
# Stack on a 2-core budget (issue: >= 90% in <= 5 M env steps): the paper's best stack arm
# (demo buffer + pre-play, no HER) with the demonstration also as a teacher, a Q-filtered
# behaviour-cloning loss on demo rows (Nair et al. 2018). Not the paper's method: compare
# with stack_human_preplay_no_her (docs/RESULTS.md, stack).
defaults:
  - override /env: stack
  - override /demo: human
  - override /preplay: demo
  - override /buffer: no_her
algo:
  bc_weight: 1.0
epochs: 300
name: stack_fast
