# The cascade: the distilled progress model scores every episode; its labelled episodes and the ones it is
# least sure of (up to teacher_share of those scored) go to the teacher scorer, the rest keep the model's
# curve; zero threshold. curate/summary.json says how many each scored and what the teacher did not spend:
#   python train.py curation=cascade curation.scorer.params.model=models/progress vlm=qwen36_27b_vllm
# (the embedded benchmark, experiment=maniskill_curation, uses teacher privileged instead)
name: cascade
scorer:
  name: distilled
  params:
    model: ${dataset.progress_model}
    threads: null
cascade:
  enabled: true
  teacher:
    name: ars      # any scorer: ars (with the vlm group), gvl, topreward, external, privileged (simulation)
    params: {}     # the teacher scorer's params (ARS: the defaults of curation=ars)
  teacher_share: 0.1   # the most episodes routed for uncertainty, as a share of those scored
  threshold: null      # null: the least sure first up to teacher_share; a number: only above it
  labelled: true       # the model's training episodes take the teacher's curves
  review_queue: true   # python -m ars.review run=<run> shows the routed episodes first
rule: zero
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
include_tail: false
score_demos: false
