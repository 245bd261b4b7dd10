env:
  task: push
  gripper_action_scale: 0.3
  redraw_solved_starts: true
  randomization:
    action_gain_scale:
    - 0.7
    - 1.3
    action_momentum:
    - 0
    - 0.5
    finger_cube_friction:
    - 0.45
    - 0.55
  backend: mujoco
  clock: true
algo:
  gamma: 0.98
  lr_actor: 0.0003
  lr_critic: 0.001
  tau: 0.005
  target_update_every: 1
  hidden:
  - 256
  - 256
  critic_layer_norm: true
  norm_eps: 0.01
  norm_clip: 5.0
  name: ddpg
  action_l2: 1.0
  clip_target: true
  noise_sigma: 0.1
  random_action_share: 0.0
  bc_weight: 100.0
  bc_q_filter: false
  bc_half_life_env_steps: null
  bc_pretrain_updates: 0
  bc_pretrain_passes: 12.8
  bc_pretrain_lr: 0.001
buffer:
  her: true
  her_k: 4
  max_agent_episodes: 4000
  max_demo_episodes: 2000
  normalizer_goals: relabelled
demo:
  tracking:
    position_gain: 20.0
    gripper_gain: 10.0
    clearance: 0.07
    contact_radius: 0.03
    retarget: true
    arrive_tolerance: 0.005
    steer_push: true
    steer_drag: false
    drag_height: 0.004
    path_share: 1.0
    land_from_above: true
    open_at_once: false
    max_action: 0.5
  source: human
  name: push_drag
  buffer: null
  n_episodes: 2000
  num_worlds: 64
  share: 0.5
  retries: 2
  randomized: true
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
  num_worlds: 16
  cycles_per_epoch: 10
  updates_per_cycle: 80
  batch_size: 256
  eval_episodes: 100
collector:
  backend: direct
  workers: 1
name: push_quick_retry_2k_arm_above_slow_pybullet_friction
seed: 1
epochs: 13
device: cpu
torch_threads: 1
video_every: 10
resume: null
resume_fallback: false
stop:
  success: 0.92
  consecutive: 2
  max_env_steps: 100000
  count_cloned: true
