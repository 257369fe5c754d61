"""Policy learning on curated chunks: pools, stratified sampler, LeRobot policies, training loop."""
