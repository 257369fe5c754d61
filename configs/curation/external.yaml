# Curves of another reward model imported from a file (app:output-normalization), zero threshold:
#   python train.py curation=external curation.scorer.params.file=robometer.parquet \
#       curation.scorer.params.model=robometer
# The file holds native prediction frames only: frame_index, raw (or progress in [0, 1]), and
# episode_index or dataset + dataset_episode_index. Curation interpolates between the native frames.
name: external
scorer:
  name: external
  params:
    file: null         # required: the predictions file (parquet or .csv)
    model: null        # robometer | lrm | r2vlm | sole_r1 | topreward: picks the output convention
    convention: null   # override the model's convention (see ars/metrics/normalization.py)
    column: null       # null: 'raw' when present, else 'progress'
rule: zero
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
include_tail: false
score_demos: false
