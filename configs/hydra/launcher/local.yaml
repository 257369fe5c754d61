# Parallel seeds on one machine through Hydra's joblib launcher: python train.py -m seed=0,1,2 hydra/launcher=local
defaults:
  - joblib

n_jobs: 2
