"""Policy learning on curated chunks: stratified demo/rollout sampling (training loop to come)."""
