# The paper's path (eq. 1-4): the recording rescaled per axis and followed at the authors' gain,
# no path option on. The paper presets pin it (`override /tracking@demo.tracking: paper`), so
# their records stay reproducible; on the command line: tracking@demo.tracking=paper.
position_gain: 10.0
gripper_gain: 10.0       # eq. 4's gain on the width error (the authors' 0.7 gives no grip in this gripper)
clearance: 0.0           # stack: > 0 bends the drag of the bottom block around the top one (metres)
contact_radius: 0.0      # > 0: near a block's start and goal the path moves with the block, not rescaled
retarget: false          # the path to a later block (stack's top) starts from where it lies at the turn
arrive_tolerance: 0.0    # > 0: the path waits (up to 5 steps) for the hand to arrive before the fingers close
steer_push: false        # a push from behind: the hand steered behind where the block is now
steer_drag: false        # a drag: the fingertips steered onto where the block is now
drag_height: 0.004       # the steered drag's fingertip target over the block's top (m; < 0: pressed in)
path_share: 1.0          # < 1: the recording played over that share of the steps, its end held after
land_from_above: false    # true: the hand held high until over where it comes down
open_at_once: false      # true: the fingers commanded fully open wherever the path is wider than they are
max_action: 1.0          # < 1: the demos' displacement command clipped to this per axis (slower demos)
