# TD3 (torchrl's TD3Loss) with the same buffer, exploration and normalisation: the paper's future work.
defaults:
  - ddpg
  - _self_
name: td3
policy_noise: 0.2
noise_clip: 0.5
policy_delay: 2         # TD3's delayed policy updates (the critic learns every update)
