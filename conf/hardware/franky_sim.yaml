# Digital twin: the real franky client against franky-sim (started and stopped by the
# script on a free loopback address), blocks placed at random where the camera sees them.
kind: franky_sim
hostname: null
relative_dynamics_factor: 0.5
seed: 0
