# What every algorithm here shares (the paper code's values: github.com/Abraham190137/panda_gym_human_RL,
# main.py and agent.py). Not an algorithm itself: pick algo=ddpg, td3 or sac.
gamma: 0.98
lr_actor: 0.001
lr_critic: 0.001
tau: 0.05              # soft target update, once per cycle ...
target_update_every: null  # ... or every N updates (null: once per cycle, after its last update)
hidden: [256, 256, 256]
critic_layer_norm: false  # true: LayerNorm after each critic hidden layer (Ball et al. 2023); not in the paper code
norm_eps: 0.01
norm_clip: 5.0
