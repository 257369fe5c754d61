# Main config of `python train.py`. Override any key on the command line, e.g.
#   python train.py curation=privileged curation.rule=stage curation.bins=8 curation.alpha=0.3
defaults:
  - ars_schema
  - _self_
  - dataset: maniskill_demo
  - curation: privileged
  - experiment: null   # experiment=<name>: an overlay reproducing a setting of the paper

stages: [curate]          # curate | train | evaluate, run in this order
seed: 0
progress_bars: true
run_dir: ${hydra:run.dir}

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
