# Smoke tests and CI: seconds per epoch.
num_worlds: 4
cycles_per_epoch: 2
updates_per_cycle: 5
batch_size: 64
eval_episodes: 4
