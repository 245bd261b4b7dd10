# @package _global_
# Stack on a 2-core budget (issue: >= 90% in <= 5 M env steps): the paper's best stack arm
# (demo buffer + pre-play, no HER) with the demonstration also as a teacher, a Q-filtered
# behaviour-cloning loss on demo rows (Nair et al. 2018), and faster-moving target networks.
# Not the paper's method: compare with stack_human_preplay_no_her (docs/RESULTS.md, stack).
defaults:
  - override /env: stack
  - override /demo: human
  - override /tracking@demo.tracking: paper  # the paper's path: its records stay reproducible
  - override /preplay: demo
  - override /tracking@preplay.tracking: paper  # the paper's path: its records stay reproducible
  - override /buffer: no_her
algo:
  # Nair et al. weigh the cloning term 1000x the actor's RL term; at 1 here the filtered cloning
  # loss was ~1% of the actor loss (a first run's epochs 0-2), too little to teach anything.
  bc_weight: 10.0
  # The targets after every update by 0.005 (TD3's and SB3's setting) instead of once per cycle by
  # 0.05: 18% of the way per cycle instead of 5%. At the paper's rate the critic's values backed
  # up about one step per epoch (mean Q falling ~0.7 per epoch for the first 10 epochs of a run),
  # slow for stack's 100 steps.
  tau: 0.005
  target_update_every: 1
epochs: 300
name: stack_fast
