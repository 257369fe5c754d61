# @package _global_
# The paper's real-robot recipe (sec:realrobot, app:realrobot-details) on a lab's own LeRobot data:
#   python train.py experiment=real_data dataset.demos=/data/demos dataset.rollouts=/data/rollouts \
#     vlm=qwen36_27b_vllm [vlm.base_url=http://gpu01:8000/v1] [eval.real_robot.baseline=bc_demo]
# - data: one or two LeRobot v3 datasets; outcome labels from next.success when recorded (or
#   dataset.outcome.kind=table dataset.outcome.table=outcomes.csv; none: unconditioned scoring only);
#   cameras, sizes, fps, state and action widths come from the datasets' metadata.
# - curation: ARS with references from the demo set (curation=ars_ref), stage bins B = 8, alpha = 0.3,
#   demos always kept, H = 50; any scorer that needs no simulator state (ars, ars_outcome, gvl, topreward,
#   external), or none (curation=vanilla: every chunk; success_only).
# - policy: pi0.5 (GPU, bf16, 200,000 steps) with 1:1 demo:rollout stratified sampling; on a CPU
#   `policy=act train.steps=20` is a smoke run of a camera + state ACT.
# - evaluation: no simulator; the run writes the real-robot session of its last checkpoint (and with
#   eval.real_robot.baseline the blind plan alternating it with the baseline), then prints the next command.
# - the RA-BC export for stock lerobot-train: <run>/curate/lerobot_weights/.
defaults:
  - override /dataset: lerobot
  - override /curation: ars_ref
  - override /policy: pi05
  - _self_

dataset:
  camera: auto           # the scorers' camera: the datasets' first video feature, or name one
  datasets: []
  outcome:
    kind: auto
# The selection rule is the preset's: curation=ars_ref is the real-robot rule (stage bins B = 8, alpha = 0.3,
# demos kept), the one experiment=stage_bins_realrobot imposes (tests/sim_eval/test_real_data_config.py keeps
# them equal); it is not imposed here, so curation=vanilla stays "every chunk" for the demo-only baseline.
curation:
  horizon: 50          # H = 50 actions on the real robot (app:realrobot-details)
  export_rabc: true
train:
  steps: 200000        # app:realrobot-details: the checkpoint at 200,000 gradient steps
  save_every: 20000
  ratio: {demo: 1.0, rollout: 1.0}
eval:
  kind: real_robot
  checkpoints: last
baseline: null
