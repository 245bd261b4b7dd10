# The learning check in the tests: Reach to >= 90% in a few minutes on 2 cores.
num_worlds: 8
cycles_per_epoch: 10
updates_per_cycle: 20
batch_size: 256
eval_episodes: 20
