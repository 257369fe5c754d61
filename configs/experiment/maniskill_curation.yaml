# @package _global_
# The curation benchmark (issue 12): the `sec:bc` / `app:bc-training-evaluation` protocol at CPU scale on the
# embedded ManiSkill scene. Rollouts only (no demo pool), the MLP chunk policy, the same steps and
# initialisation per seed for every method, two checkpoints per run, every checkpoint on the same stored
# held-out states. One job per method x seed:
#   python train.py -m experiment=maniskill_curation \
#       curation=vanilla,success_only,privileged,privileged_stage,random_keep,expert_only seed=0,1,2 hydra/launcher=local
# `make benchmark` generates the data first, runs the jobs that have no results yet and writes the report.
# Design iterations use the dev bank: eval.bank=${dataset.build.out}/banks/dev.json eval.results=outputs/benchmark_dev/results
defaults:
  - override /dataset: maniskill_benchmark
  - override /policy: mlp_chunk

baseline: null   # every method is its own job (no in-run vanilla baseline)

train:
  steps: 6000
  batch_size: 256
  save_every: 3000
  ratio: {demo: 0.0, rollout: 1.0}   # the simulation protocol: rollouts only

policy:
  params:
    loss: l1

curation:
  cascade:   # curation=cascade here: the privileged scorer is the teacher (as for curation=distilled's model)
    teacher: {name: privileged, params: {}}

eval:
  bank: ${dataset.build.out}/banks/test.json
  results: outputs/benchmark/results
  max_steps: 120
  n_videos: 0
  workers: 1   # the grid runs two jobs at once (one core each)
  checkpoints: all

hydra:
  sweep:
    dir: outputs/benchmark/runs   # fixed, so a rerun resumes each job where it stopped
    subdir: ${hydra:runtime.choices.curation}/seed_${seed}
