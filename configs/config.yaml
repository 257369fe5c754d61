# Main config of `python train.py`. Override any key on the command line, e.g.
#   python train.py curation=privileged curation.rule=stage curation.bins=8 curation.alpha=0.3
defaults:
  - ars_schema
  - _self_
  - dataset: maniskill_mix   # make demo generates it first; dataset=maniskill_demo: rendered, for ARS
  - curation: privileged
  - policy: mlp_chunk
  - ray: local         # where executor=ray runs: local (this machine) | cluster (ray.address=auto)
  - vlm: null          # vlm=<endpoint> for ARS scorers: qwen36_27b_vllm, openai_compatible, sim_oracle
  - experiment: null   # experiment=<name>: an overlay reproducing a setting of the paper

stages: [curate, train, evaluate]   # any of them, run in this order
baseline: vanilla   # also train + evaluate vanilla BC on every chunk, reported beside (null: skip; doubles training)
seed: 0
progress_bars: true
run_dir: ${hydra:runtime.output_dir}   # hydra.run.dir, or the job folder of a multirun

train:
  steps: 6000         # gradient steps at global batch size: a CPU-sized budget (see docs/pipeline.md)
  batch_size: 256
  save_every: 3000
  ratio: {demo: 1.0, rollout: 1.0}   # demo:rollout draws; {demo: 0, rollout: 1} = rollouts only
  mixed_precision: null   # no | bf16 | fp16; null follows policy dtype (pi05: bfloat16 -> bf16)

curate:
  from_run: null      # stages=[train]: reuse <from_run>/curate

eval:
  n_episodes: 30      # per checkpoint, seeded initial states disjoint from the training data
  seed: 1000
  max_steps: 120      # control steps (12 s at 10 Hz; expert demos take about 4 s)
  n_videos: 1
  workers: 2          # processes evaluating at once (local); each steps one scene on one core
  checkpoints: all    # all | last
  from_run: null      # stages=[evaluate]: evaluate <from_run>/train/checkpoints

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
