# The embedded default (make demo): the curation benchmark's data at demo size: 200 mixed-quality behaviour
# rollouts (sim_eval/maniskill/fault_mix.py) and 100 clean expert episodes as the demo pool, simulated without
# rendering. Generated before the run (make demo does it):
#   python -m sim_eval.datagen.benchmark_data out=data/maniskill_mix rollouts=200 experts=100
# For ARS on rendered video use dataset=maniskill_demo (20 demos + 40 rollouts rendered at 128 px).
defaults:
  - maniskill_benchmark
  - _self_

name: maniskill_mix
build:
  out: ${paths.data_dir}/maniskill_mix
  n_rollouts: 200
  n_demos: 100
