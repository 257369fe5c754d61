# Rendered ManiSkill data for ARS on video: a pick-and-place scene family, 20 clean expert demos and 40
# mixed-quality rollouts (missed grasps, drops, pushes, pauses, regrasps), built by train.py's data step
# before the curate stage (sim_eval/datagen/dataset_build.py), once.
name: maniskill_demo
camera: observation.images.main
references: ${ars_root:}/configs/references/maniskill_demo.yaml   # text references for curation=ars_ref
datasets:
  - name: maniskill_demos
    repo_id: ars_learn/maniskill_demos
    root: ${paths.data_dir}/maniskill_demo/maniskill_demos
    source: demo
  - name: maniskill_rollouts
    repo_id: ars_learn/maniskill_rollouts
    root: ${paths.data_dir}/maniskill_demo/maniskill_rollouts
    source: rollout
outcome:
  kind: feature          # the simulator's success check at the last frame
  feature: next.success
build:
  kind: maniskill_demo   # built by train.py if absent; seeded, resumes if interrupted
  out: ${paths.data_dir}/maniskill_demo
  n_demos: 20
  n_rollouts: 40
  seed: 0
  image_size: 128
