# The paper's human buffer: a VR recording augmented into n_episodes successful episodes.
source: human
name: ${env.task}      # a shipped recording (push_pickup, push_drag, pick_and_place, stack) or a demo file
buffer: null           # or a buffer written by scripts/augment_demo.py (skips generation)
n_episodes: 5000       # the paper code's pick-and-place buffer held 5,000
num_worlds: 64
share: 0.25
retries: 0             # a failed draw of starts and goals is tried again (new noise) this many times: hard draws reach the buffer
randomized: false      # true: augment under env.randomization (the demos then show each world's reach and finger start)
noise:                 # drawn per episode; process: authors (the paper code's) or euler (torchrl_demoaug/demos/noise.py)
  sigma: [0.0, 0.3]
  theta: [0.1, 0.5]
  process: authors
tracking:  # the follower (demos/tracking.py Tracking); these values are the paper's path
  # eq. 4's gain on (target - ee position); 20 keeps a third more stack attempts
  # (docs/BENCHMARKS.md, tracking choices), not the paper presets' buffers.
  position_gain: 10.0
  clearance: 0.0         # stack: > 0 bends the drag of the bottom block around the top one (metres)
  contact_radius: 0.0    # > 0: near a block's start and goal the path moves with the block, not rescaled
  retarget: false        # the path to a later block (stack's top) starts from where it lies at the turn
  arrive_tolerance: 0.0  # > 0: the path waits (up to 5 steps) for the hand to arrive before the fingers close
  steer_push: false      # a push from behind: the hand steered behind where the block is now (docs/DEMOS.md)
