wandb: true
mode: offline          # `wandb sync <run>/wandb/offline-run-*` uploads later; online needs a login
project: torchrl-demoaug
exp_name: ${name}_seed${seed}
