# The quick recipe's epoch (conf/recipe/quick.yaml): 10 cycles x 16 episodes, each cycle followed by
# 80 updates of 256 (as many sampled transitions per env step as the paper's epoch), so the
# policy improves every 800 env steps (the paper's every 3,200), and a 100-episode evaluation:
# the quick presets stop on it (conf/recipe/quick.yaml), and 40 episodes stopped a seed whose
# policy then made 0.86 over 200.
num_worlds: 16
cycles_per_epoch: 10
updates_per_cycle: 80
batch_size: 256
eval_episodes: 100
