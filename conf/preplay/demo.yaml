# Pre-play: in `share` of the episodes the first n ~ U{0..T-1} steps follow a
# trajectory generated from `demo` for the episode's own start and goal, followed as the demo
# buffer's episodes are (conf/tracking/; the paper presets pin tracking/paper.yaml).
defaults:
  - /tracking@tracking: every_option
  - _self_
enabled: true
share: 0.5
demo: ${env.task}
noise:
  sigma: [0.0, 0.3]
  theta: [0.1, 0.5]
  process: authors
# Reverse curriculum (not the paper's; learner/preplay.py ReverseCurriculum): null keeps
# n ~ U{0..T-1} throughout; otherwise {start, step, success}: the first floor of n and its
# step back (shares of the episode), and the policy's success from the floor that moves it;
# with band (a share of the episode), judged on hand-overs in floor..floor+band only.
curriculum: null
