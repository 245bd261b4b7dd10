env:
  task: push
  gripper_action_scale: 0.3
  redraw_solved_starts: true
  randomization: none
  backend: mujoco
  clock: false
algo:
  gamma: 0.98
  lr_actor: 0.001
  lr_critic: 0.001
  tau: 0.05
  target_update_every: null
  hidden:
  - 256
  - 256
  - 256
  critic_layer_norm: false
  norm_eps: 0.01
  norm_clip: 5.0
  name: ddpg
  action_l2: 1.0
  clip_target: true
  noise_sigma: 0.2
  random_action_share: 0.3
  bc_weight: 0.0
  bc_q_filter: true
  bc_half_life_env_steps: null
  bc_pretrain_updates: 0
  bc_pretrain_passes: null
  bc_pretrain_lr: 0.001
buffer:
  her: true
  her_k: 4
  max_agent_episodes: 20000
  max_demo_episodes: 5000
  normalizer_goals: relabelled
demo:
  tracking:
    position_gain: 10.0
    gripper_gain: 10.0
    clearance: 0.0
    contact_radius: 0.0
    retarget: false
    arrive_tolerance: 0.0
    steer_push: false
    steer_drag: false
    drag_height: 0.004
    path_share: 1.0
    land_from_above: false
    open_at_once: false
    max_action: 1.0
  source: human
  name: push_drag
  buffer: null
  n_episodes: 5000
  num_worlds: 64
  share: 0.25
  retries: 0
  randomized: false
  noise:
    sigma:
    - 0.0
    - 0.3
    theta:
    - 0.1
    - 0.5
    process: authors
preplay:
  tracking:
    position_gain: 10.0
    gripper_gain: 10.0
    clearance: 0.0
    contact_radius: 0.0
    retarget: false
    arrive_tolerance: 0.0
    steer_push: false
    steer_drag: false
    drag_height: 0.004
    path_share: 1.0
    land_from_above: false
    open_at_once: false
    max_action: 1.0
  enabled: false
logger:
  wandb: true
  mode: offline
  project: torchrl-demoaug
  exp_name: ${name}_seed${seed}
scale:
  num_worlds: 64
  cycles_per_epoch: 20
  updates_per_cycle: 40
  batch_size: 1024
  eval_episodes: 40
collector:
  backend: direct
  workers: 1
name: push_drag_rerun
seed: 0
epochs: 50
device: cpu
torch_threads: 1
video_every: 10
resume: null
resume_fallback: false
stop:
  success: 0.9
  consecutive: 3
  max_env_steps: 2500000
  count_cloned: false
