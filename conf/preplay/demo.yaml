# Pre-play: in `share` of the episodes the first n ~ U{0..T-1} steps follow a
# trajectory generated from `demo` for the episode's own start and goal.
enabled: true
share: 0.5
demo: ${env.task}
noise:
  sigma: [0.0, 0.3]
  theta: [0.1, 0.5]
  process: authors
tracking:  # of the follower that drives the pre-played steps: as the demo buffer's (conf/demo/human.yaml)
  position_gain: 10.0
  clearance: 0.0
  contact_radius: 0.0
  retarget: false
  arrive_tolerance: 0.0
  steer_push: false
# Reverse curriculum (not the paper's; learner/preplay.py ReverseCurriculum): null keeps
# n ~ U{0..T-1} throughout; otherwise {start, step, success}: the first floor of n and its
# step back (shares of the episode), and the policy's success from the floor that moves it;
# with band (a share of the episode), judged on hand-overs in floor..floor+band only.
curriculum: null
