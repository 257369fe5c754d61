# A progress model distilled from a teacher scorer (python -m ars.distill), zero threshold. It reads the
# run's camera (dataset.camera) and observation.state only, never privileged.* features:
#   python -m ars.distill teacher=<a scored run> labelled=0.2 out=models/progress
#   python train.py curation=distilled curation.scorer.params.model=models/progress
name: distilled
scorer:
  name: distilled
  params:
    model: ${dataset.progress_model}   # a saved model folder, or a distillation run's out folder
    threads: null                      # torch threads while scoring (null: torch's default)
rule: zero
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
include_tail: false
score_demos: false
