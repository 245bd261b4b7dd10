# @package _global_
# The quick recipe with every part stack needs, the same on every task (presets
# conf/exp/<task>_quick_retry_2k.yaml): the episode clock in the observation, every path option
# of the augmentation, failed draws tried twice more, 2,000 demo episodes, and the actor cloned on
# them before the first episode, its evaluation the first of the stop rule's two. Not the
# paper's method; docs/RESULTS.md ("One recipe") measures it on each task.
defaults:
  - quick
  - override /tracking@demo.tracking: every_option  # every path option, at gain 20 (docs/DEMOS.md, "Path options")
  - _self_
env:
  clock: true              # the demonstrations follow a time-indexed path: the policy knows where in it it is
algo:
  bc_pretrain_passes: 12.8 # 10,000 updates of 256 on stack's 2,000 x 100 rows, 5,000 on 50-step tasks
demo:
  n_episodes: 2000
  retries: 2               # a failed draw of starts and goals tried twice more: the hard draws reach the buffer
buffer:
  max_demo_episodes: 2000
stop:
  count_cloned: true       # a cloned actor that already solves the task needs one epoch to confirm it, not two
