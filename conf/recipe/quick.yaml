# @package _global_
# The quick recipe: one demonstration to a solved task in minutes on 2 cores, the same parts on
# every task (presets conf/exp/<task>_quick.yaml). Not the paper's method; each part is one
# override away, and the ablation rows of docs/RESULTS.md ("Quick recipe") measure the main ones.
defaults:
  - override /scale: quick
algo:
  bc_weight: 100.0         # the demo rows also teach the actor directly (behaviour cloning) ...
  bc_q_filter: false       # ... all of them: a young critic's Q-filter lets through 6-18% of the rows
  lr_actor: 0.0003         # an actor that leaves the demonstration slowly
  hidden: [256, 256]       # two layers, not the paper's three: cheaper updates
  noise_sigma: 0.1         # exploration that keeps a grasp: at the paper's 0.2 (and cloning weight 10)
  random_action_share: 0.0 # the agent's own episodes almost never succeeded (0.02 against 0.2-0.5)
  tau: 0.005               # targets move after every update ...
  target_update_every: 1
  critic_layer_norm: true  # ... and LayerNorm keeps the critic stable at this update rate
demo:
  n_episodes: 1000         # 15 s of augmentation instead of the paper's 5,000 in 70 s
  share: 0.5               # half of every batch from the demo buffer (Ball et al. 2023's 50/50), not the paper's 25%
buffer:
  max_demo_episodes: 1000
stop:
  # Two 100-episode evaluations in a row at >= 0.92: a policy that succeeds in 0.88 of its
  # episodes passes both 2% of the time, one at 0.95 88% of the time (binomial).
  success: 0.92
  consecutive: 2
torch_threads: null        # the updates on every core: a quick run has the machine to itself
