# Seeds in parallel on this machine (pip install -e ".[launchers]"):
#   python scripts/train.py -m hydra/launcher=local_seeds +exp=push_drag seed=0,1,2
defaults:
  - joblib
n_jobs: 3
