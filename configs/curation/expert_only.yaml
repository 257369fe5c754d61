# The ceiling of the curation benchmark: behaviour cloning on the pool of clean expert episodes alone (as
# many episodes as there are behaviour rollouts), none of the behaviour data. The rollouts are still scored
# so the report shows their curves, but no rollout chunk is drawn.
name: expert_only
scorer:
  name: privileged
  params: {}
rule: none
horizon: 10
score_demos: false
train_ratio: {demo: 1.0, rollout: 0.0}
