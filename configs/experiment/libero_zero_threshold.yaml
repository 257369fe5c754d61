# @package _global_
# The simulation protocol of the paper (sec:bc): zero threshold, H = 10, rollouts only, demos not scored.
curation:
  rule: zero
  horizon: 10
  score_demos: false
train:
  ratio: {demo: 0.0, rollout: 1.0}   # rollouts only
