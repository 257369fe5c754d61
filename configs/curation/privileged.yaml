# Hand-designed privileged progress from simulator state (app:privileged-progress), zero threshold.
name: privileged
scorer:
  name: privileged
  params: {}
rule: zero
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
include_tail: false
score_demos: false
