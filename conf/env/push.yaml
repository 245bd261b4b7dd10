# panda-gym PandaPush (fingers free, as the paper); 50 steps per episode
task: push
# The paper code's action semantics (its main.py steps every env with action * [1, 1, 1, 0.3]):
# a unit gripper action moves the width target 0.06 m instead of panda-gym's 0.2 m.
gripper_action_scale: 0.3
# The paper code draws a new start while the block already lies on its goal (no free successes).
redraw_solved_starts: true
# Domain randomisation (sim/randomization.py, docs/ENVIRONMENTS.md): none, light, paper_hardware,
# or a mapping of ranges, e.g. env.randomization='{preset: light, action_latency: [0, 2]}'.
randomization: none
# The physics engine: mujoco (C MuJoCo, the results' engine) or warp (MuJoCo Warp, on `device`; needs
# pip install -e '.[warp]'; docs/ENVIRONMENTS.md, "Physics backends").
backend: mujoco
# true: the observation ends with the share of the episode elapsed (t / T), so that a policy can
# follow a time-indexed path such as an augmented demonstration's (docs/ENVIRONMENTS.md).
clock: false
