name: push_sb3_ddpg_her
seed: 0
env:
  task: push
demo:
  source: none
sb3:
  out: /root/runs/push/push_sb3_ddpg_her/seed0
  task: push
  seed: 0
  eval_every: 64000
  eval_episodes: 40
  success: 0.9
  consecutive: 3
  max_env_steps: 2500000
  max_seconds: 3600.0
  torch_threads: 1
