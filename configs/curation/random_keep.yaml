# Random-keep control: keep as many rollout chunks as the zero threshold keeps on the privileged curves
# (the same retained ratio as curation=privileged, same horizon), but chosen uniformly at random, seeded by
# the run's seed (curation.random_seed: null). It tells "less data" apart from "better data":
#   python train.py curation=random_keep [seed=1] [curation.random_ratio=0.5]
name: random_keep
scorer:
  name: privileged
  params: {}
rule: random_keep
random_ratio: zero   # zero: the zero rule's retained ratio on the same curves | a number in (0, 1]
random_seed: null    # null: the run's top-level seed
horizon: 10
include_tail: false
score_demos: false
