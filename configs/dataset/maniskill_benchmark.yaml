# The curation benchmark's data (issue 12, `sec:bc` at CPU scale): behaviour rollouts of mixed quality from
# sim_eval/maniskill/fault_mix.py and a pool of clean expert episodes (the expert-only reference row), simulated
# without rendering. Generated beforehand, never inside a stage (make benchmark / make demo do it):
#   python -m sim_eval.datagen.benchmark_data out=data/benchmark rollouts=300 experts=300
name: maniskill_benchmark
camera: observation.images.main   # present only after `benchmark_data ... render=true`
references: ${ars_root:}/configs/references/maniskill_demo.yaml   # text references for curation=ars_ref
datasets:
  - name: benchmark_rollouts
    repo_id: ars_learn/benchmark_rollouts
    root: ${dataset.build.out}/rollouts
    source: rollout
  - name: benchmark_experts
    repo_id: ars_learn/benchmark_experts
    root: ${dataset.build.out}/experts
    source: demo
outcome:
  kind: feature
  feature: next.success
# curation=distilled / cascade: the model make benchmark trains (teacher: privileged progress on a seeded
# 20 % of the rollouts, 64 px frames + proprioception; sim_eval/benchmark_distill.py)
progress_model: ${dataset.build.out}/distilled/privileged_l20_s0
build:
  kind: maniskill_benchmark   # refuses to start (with the command to run) when the data is missing
  out: ${paths.data_dir}/benchmark
  n_rollouts: 300   # behaviour rollouts
  n_demos: 300      # clean expert episodes (the expert pool)
  seed: 0
  image_size: 64
