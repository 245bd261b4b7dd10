# One SLURM job per run (pip install -e ".[launchers]"):
#   python scripts/train.py -m hydra/launcher=slurm +exp=stack_human_preplay seed=0,1,2,3,4
defaults:
  - submitit_slurm
timeout_min: 1440
cpus_per_task: 8
gpus_per_node: 0
mem_gb: 32
nodes: 1
tasks_per_node: 1
