# A 2-core machine: an epoch of 10 x 16 = 160 episodes and 10 x 40 updates of 256.
num_worlds: 16
cycles_per_epoch: 10
updates_per_cycle: 40
batch_size: 256
eval_episodes: 20
