# TOPReward: log P("True") to "is the task complete after these frames?" for every video prefix, with the
# zero threshold of the simulation protocol. Needs a VLM endpoint serving token log-probs, without
# thinking (the first answer token is read), e.g. Qwen3-VL-Instruct on vLLM:
#   python train.py curation=topreward vlm=openai_compatible vlm.model=Qwen/Qwen3-VL-32B-Instruct
name: topreward
scorer:
  name: topreward
  params:
    normalization: linear  # linear: (max(logp, -30) + 30) / 30 (primary) | prob: exp(logp)
    top_logprobs: 20       # alternatives listed per token (1..20); "True" outside them counts as -30
    prefix_stride: 1       # 1: a query for every frame (the paper's protocol); s: every s-th and the last
    max_frames: null       # frames shown per prefix; null: all frames 0..t (the paper's protocol)
    hints: null            # a task-hints file, the same as ARS gets
rule: zero
horizon: 10
bins: 8
alpha: 0.3
require_positive: false
include_tail: false
score_demos: false
concurrency: 4      # trajectories at once; each sends one query per prefix (the vlm config caps them)
max_runs: 2
