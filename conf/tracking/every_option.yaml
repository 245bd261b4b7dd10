# Every path option of the augmentation (docs/DEMOS.md, "Path options"), the default follower of
# a demo buffer and of pre-play: more of a recording's attempts succeed, on every shipped and
# unseen recording (docs/BENCHMARKS.md, "every path option": these values; benchmarks/bench_augment.py
# reads them from here). Each option acts only where its geometry arises
# (clearance and retarget on stack, steer_push on a push from behind, steer_drag on a drag). Not the paper's method:
# tracking/paper.yaml is.
position_gain: 20.0      # eq. 4's gain on (target - ee position), twice the authors': the hand keeps up under noise
gripper_gain: 10.0       # eq. 4's gain on the width error (the authors' 0.7 gives no grip in this gripper)
clearance: 0.07          # stack: the bottom block's drag bent 7 cm around the top block
contact_radius: 0.03     # within 3 cm of a block's start and goal the path moves with the block
retarget: true           # the path to stack's top block starts from where it lies at the turn
arrive_tolerance: 0.005  # the path waits for the hand to come within 5 mm before the fingers close
steer_push: true         # a push from behind: the hand steered behind where the block is now
steer_drag: true         # a drag: the fingertips set on the block where it is now and led on to the goal
drag_height: 0.004       # the steered drag's fingertip target over the block's top (m; < 0: pressed in)
path_share: 1.0          # the recording stretched over the whole episode (the paper's timing)
land_from_above: false    # true: the hand held high until over where it comes down
open_at_once: false      # true: the fingers commanded fully open wherever the path is wider than they are
max_action: 1.0          # < 1: the demos' displacement command clipped to this per axis (slower demos)
