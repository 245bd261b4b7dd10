# DDPG as in the paper's code (shared/reference/paper_code_facts.md).
name: ddpg
gamma: 0.98
lr_actor: 0.001
lr_critic: 0.001
tau: 0.05              # soft target update, once per cycle
policy_delay: 1        # the actor is updated every policy_delay-th update (TD3: 2)
action_l2: 1.0         # actor loss: -Q + action_l2 * mean(a^2)
clip_target: true      # critic target clipped to [-1/(1-gamma), 0]
hidden: [256, 256, 256]
noise_sigma: 0.2       # exploration: Gaussian on the action ...
random_action_share: 0.3  # ... and this share of actions uniformly random
norm_eps: 0.01
norm_clip: 5.0
