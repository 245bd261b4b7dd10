# panda-gym PandaReach (fingers free): the quickest check that learning works
task: reach
# Not a paper task: panda-gym's semantics (a unit gripper action moves the width target 0.2 m; no redraws).
gripper_action_scale: 1.0
redraw_solved_starts: false
# Domain randomisation (sim/randomization.py, docs/ENVIRONMENTS.md): none, light, paper_hardware,
# or a mapping of ranges, e.g. env.randomization='{preset: light, action_latency: [0, 2]}'.
randomization: none
# The physics engine: mujoco (C MuJoCo, the results' engine) or warp (MuJoCo Warp, on `device`; needs
# pip install -e '.[warp]'; docs/ENVIRONMENTS.md, "Physics backends").
backend: mujoco
# true: the observation ends with the share of the episode elapsed (t / T), so that a policy can
# follow a time-indexed path such as an augmented demonstration's (docs/ENVIRONMENTS.md).
clock: false
