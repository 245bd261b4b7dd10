# Digital twin: the project's MuJoCo sim is the robot and the world; blocks are really moved.
kind: mujoco
seed: 0
