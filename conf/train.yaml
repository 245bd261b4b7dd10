# python scripts/train.py +exp=<preset> [overrides]; presets in conf/exp/.
defaults:
  - env: push
  - algo: ddpg
  - buffer: her
  - demo: none
  - preplay: none
  - logger: default
  - scale: paper
  - collector: direct
  - override hydra/job_logging: run_log
  - _self_

name: ${env.task}_${demo.source}   # label of the experiment in logs and plots (presets set their own)
seed: 0
epochs: 50
device: cpu          # cuda: networks and updates on the GPU; the MuJoCo worlds stay on the CPU
torch_threads: 1      # intra-op threads of the updates (collection always uses 1: more spin against the
                      # physics threads); null: one per core, faster on an otherwise idle machine only
                      # (docs/BENCHMARKS.md): with other busy processes beside it, far slower
video_every: 10      # epochs between policy videos (0: none)
resume: null         # a run directory: continue it from its last checkpoint
resume_fallback: false  # true: from the checkpoint before the last (when the last is damaged)
stop:                # end before `epochs` (the results runs' rule); null: never
  success: null      # evaluation success at or above this ...
  consecutive: 3     # ... on this many evaluations in a row
  max_env_steps: null  # or once this many env steps have been collected
  count_cloned: false  # true: the cloned actor's evaluation (algo.bc_pretrain_*) is the first of the row

hydra:
  output_subdir: null  # train_config.yaml and provenance.json say what ran; a refused launch then writes nothing
  run:
    dir: ${resume_or:${resume},runs/${env.task}/${now:%Y-%m-%d_%H-%M-%S}_seed${seed}}
  sweep:
    dir: runs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [resume]
