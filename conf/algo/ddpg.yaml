# DDPG as in the paper's code.
defaults:
  - _shared
  - _self_
name: ddpg
action_l2: 1.0         # actor loss: -Q + action_l2 * mean(a^2)
clip_target: true      # critic target clipped to [-1/(1-gamma), 0]
noise_sigma: 0.2       # exploration: Gaussian on the action ...
random_action_share: 0.3  # ... and this share of actions uniformly random
bc_weight: 0.0         # > 0: Q-filtered behaviour cloning on demo rows (Nair et al. 2018); not in the paper
bc_q_filter: true      # false: clone every demo row, not only those the critic rates above the policy's action
bc_half_life_env_steps: null  # the cloning weight halves every this many env steps (null: constant)
bc_pretrain_updates: 0   # > 0: the actor cloned on the demo buffer this many steps before the first episode
bc_pretrain_passes: null  # or: as many steps as this many passes over the demo buffer's rows (then updates 0)
bc_pretrain_lr: 0.001     # ... at this Adam learning rate (learner/pretraining.py)
