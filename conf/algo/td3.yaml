# TD3 (torchrl's TD3Loss) with the same buffer, exploration and normalisation: the paper's future work.
defaults:
  - _shared
  - _self_
name: td3
policy_noise: 0.2       # target policy smoothing
noise_clip: 0.5
policy_delay: 2         # TD3's delayed policy updates (the critic learns every update)
noise_sigma: 0.2        # exploration, as DDPG's
random_action_share: 0.3
