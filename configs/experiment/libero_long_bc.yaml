# @package _global_
# The LIBERO-Long BC protocol (sec:bc, app:bc-training-evaluation) on a collected rollout dataset
# (python -m sim_eval.datagen.libero_collect ... out=data/libero): H = 10, rollouts only, pi0.5, 30k gradient
# steps, a checkpoint every 2k, each evaluated on libero_10 (10 tasks x 100 rollouts) by the evaluate
# stage. The selection rule comes from the curation preset (vanilla: none, success_only, and the zero
# threshold for every scorer preset), so one multirun gives the rows of tab:libero:
#   python train.py -m experiment=libero_long_bc seed=0,1,2 hydra/launcher=slurm \
#       curation=vanilla,success_only,privileged
#   python train.py -m experiment=libero_long_bc seed=0,1,2 hydra/launcher=slurm \
#       curation=ars,ars_outcome vlm=qwen36_27b_vllm curation.scorer.params.hints=configs/hints/libero_long.yaml
#   python -m sim_eval.aggregate results=results/libero_long
defaults:
  - override /dataset: lerobot
  - override /policy: pi05
stages: [curate, train, evaluate]
dataset:
  name: libero_long
  camera: observation.images.image
  datasets:
    - name: libero_rollouts
      repo_id: ars_learn/libero_rollouts
      root: ${oc.env:ARS_LIBERO_DATA,${paths.data_dir}/libero/dataset}
      source: rollout
  outcome:
    kind: feature
    feature: next.success
curation:
  horizon: 10
  score_demos: false
policy:
  params:
    pretrained: lerobot/pi05_base
baseline: null   # vanilla is its own row (curation=vanilla); no second 30k-step run per job

train:
  steps: 30000
  save_every: 2000
  ratio: {demo: 0.0, rollout: 1.0}
eval:
  kind: libero
  libero:
    suite: libero_10
    rollouts: 100
    every: 2000
    workers: 4
    results: ${oc.env:ARS_LIBERO_RESULTS,results/libero_long}
