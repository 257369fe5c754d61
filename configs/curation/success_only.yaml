# Success-only BC: keep every chunk of trajectories labelled successful (needs dataset.outcome).
name: success_only
scorer:
  name: privileged
  params: {}
rule: success_only
horizon: 10
score_demos: false
