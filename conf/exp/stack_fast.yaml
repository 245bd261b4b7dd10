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
  # Nair et al. weigh the cloning term 1000x the actor's RL term; at 1 here the filtered cloning
  # loss was ~1% of the actor loss (a first run's epochs 0-2), too little to teach anything.
  bc_weight: 10.0
epochs: 300
name: stack_fast
