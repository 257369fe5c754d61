# @package _global_
# The real-robot selection rule of the paper (sec:realrobot): stage-dependent thresholds with B = 8 bins,
# alpha = 0.3, demos always kept, horizon H = 50 actions. The scorer stays whatever curation= chose
# (ARS with references in production; privileged progress on the embedded demo data).
curation:
  rule: stage
  bins: 8
  alpha: 0.3
  horizon: 50
  require_positive: false
