# GVL-style single prompt (app:gvl-single-prompt) with the zero threshold of the simulation protocol.
# Needs a VLM endpoint (the top-level vlm group):
#   python train.py curation=gvl vlm=qwen36_27b_vllm [curation.scorer.params.order=chronological]
name: gvl
scorer:
  name: gvl
  params:
    order: shuffled      # shuffled (GVL's protocol: reference first, the rest permuted) | chronological
    seed: 0              # shuffle seed (combined with dataset and episode: reruns show the same order)
    max_frames: null     # null: every frame (the paper's protocol); N: N evenly spaced frames
    hints: null          # a task-hints file, the same one ARS gets (configs/hints/libero_long.yaml)
    max_attempts: 2      # requests per trajectory while the reply cannot be parsed
rule: zero
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
include_tail: false
score_demos: false
concurrency: 16     # trajectories scored at once (the vlm config caps requests in flight)
max_runs: 2
