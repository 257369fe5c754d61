# The embedded default: a ManiSkill pick-and-place scene family, 20 clean expert demos and 40
# mixed-quality rollouts (missed grasps, drops, pushes, pauses, regrasps), built once by `make demo`.
name: maniskill_demo
camera: observation.images.main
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
  kind: maniskill_demo   # built if absent; generation is seeded and resumes if interrupted
  out: ${paths.data_dir}/maniskill_demo
  n_demos: 20
  n_rollouts: 40
  seed: 0
  image_size: 128
