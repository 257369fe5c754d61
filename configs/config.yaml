# Main config of `python train.py`. Override any key on the command line, e.g.
#   python train.py curation=privileged curation.rule=stage curation.bins=8 curation.alpha=0.3
defaults:
  - ars_schema
  - _self_
  - dataset: maniskill_demo
  - curation: privileged
  - policy: act_small
  - experiment: null   # experiment=<name>: an overlay reproducing a setting of the paper

stages: [curate]          # curate | train | evaluate, run in this order
seed: 0
progress_bars: true
run_dir: ${hydra:runtime.output_dir}   # hydra.run.dir, or the job folder of a multirun

train:
  steps: 300          # gradient steps at global batch size; a real run needs far more (see README)
  batch_size: 32
  save_every: 100
  ratio: null         # e.g. {demo: 1, rollout: 1} (real-robot 1:1) or {rollout: 1} (simulation protocol)

curate:
  from_run: null      # stages=[train]: reuse <from_run>/curate

paths:
  data_dir: ${oc.env:ARS_DATA_DIR,${ars_root:}/data}
  cache_dir: ${paths.data_dir}/score_cache

hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}_${hydra:runtime.choices.curation}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra:job.num}
  job:
    chdir: false
