# Vanilla BC: keep every chunk. The scorer still runs so the report can show the curves.
name: vanilla
scorer:
  name: privileged
  params: {}
rule: none
horizon: 10
score_demos: false
