# Privileged progress with the stage-dependent threshold of the real-robot protocol (B = 8, alpha = 0.3).
name: privileged_stage
scorer:
  name: privileged
  params: {}
rule: stage
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
score_demos: false
