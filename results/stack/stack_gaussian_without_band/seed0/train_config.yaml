env:
  task: stack
  gripper_action_scale: 0.3
  redraw_solved_starts: true
  randomization: none
algo:
  gamma: 0.98
  lr_actor: 0.001
  lr_critic: 0.001
  tau: 0.005
  target_update_every: 1
  hidden:
  - 256
  - 256
  - 256
  critic_layer_norm: true
  norm_eps: 0.01
  norm_clip: 5.0
  name: ddpg
  action_l2: 1.0
  clip_target: true
  noise_sigma: 0.2
  random_action_share: 0.0
  bc_weight: 10.0
buffer:
  her: false
  her_k: 4
  max_agent_episodes: 20000
  max_demo_episodes: 5000
  normalizer_goals: relabelled
demo:
  source: human
  name: ${env.task}
  buffer: /root/runs/demo_buffers/stack_stack_5000_authors_g0.3_p20/buffer
  n_episodes: 5000
  num_worlds: 64
  share: 0.25
  noise:
    sigma:
    - 0.0
    - 0.3
    theta:
    - 0.1
    - 0.5
    process: authors
  tracking:
    position_gain: 20.0
preplay:
  enabled: true
  share: 0.5
  demo: ${env.task}
  noise:
    sigma:
    - 0.0
    - 0.3
    theta:
    - 0.1
    - 0.5
    process: authors
  tracking:
    position_gain: 20.0
  curriculum:
    start: 0.8
    step: 0.1
    success: 0.5
    band: null
logger:
  wandb: true
  mode: offline
  project: torchrl-demoaug
  exp_name: ${name}_seed${seed}
scale:
  num_worlds: 64
  cycles_per_epoch: 20
  updates_per_cycle: 80
  batch_size: 1024
  eval_episodes: 40
collector:
  backend: direct
  workers: 1
name: stack_gaussian_without_band
seed: 0
epochs: 40
device: cpu
torch_threads: 1
video_every: 0
resume: null
stop:
  success: 0.9
  consecutive: 3
  max_env_steps: 5000000
