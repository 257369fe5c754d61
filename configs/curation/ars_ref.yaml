# ARS with in-context references and the stage-dependent threshold B = 8, alpha = 0.3 (real-robot protocol). Needs a VLM:
#   python train.py curation=ars vlm=qwen36_27b_vllm      (or vlm=sim_oracle offline, a test double)
name: ars_ref
scorer:
  name: ars
  params:
    workflow: full       # full | single_context | no_verification | no_inspection_no_verification
    use_outcome: false
    references: ${dataset.references}   # the data's references: a file, or from_demos (the demo set's frames)
    candidate_scorer: null
    hints: null          # a task-hints file (see ars/scorers/task_hints.py)
    max_attempts: 2      # runs per trajectory before it is marked failed
    harness: {}          # ars/harness/settings.py
    loop: {}             # ars/agent/loop.py LoopSettings
rule: stage
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
include_tail: false
score_demos: false
concurrency: 16     # trajectories scored at once (the vlm config caps requests in flight)
max_runs: 2
