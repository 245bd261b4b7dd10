# The paper's epoch: 20 cycles x 64 episodes = 1280 episodes, and 20 x 40
# updates of 4 x 256 transitions (the authors summed 4 workers' gradients).
num_worlds: 64
cycles_per_epoch: 20
updates_per_cycle: 40
batch_size: 1024
eval_episodes: 40
