# A small MLP action-chunk policy (policy/mlp_chunk, a LeRobot policy type) on robot state plus object and
# goal positions relative to the gripper. Trains at 154-174 steps/s (batch 256, one core per job) in the
# benchmark grid: the policy of the curation benchmark and of the demo. Chunk size = curation.horizon.
name: mlp_chunk
inputs: state
state_key: observation.state
env_state_keys:
  - privileged.object_pos - privileged.tcp_pos
  - privileged.goal_pos - privileged.object_pos
  - privileged.other_pos - privileged.tcp_pos
  - privileged.goal_pos - privileged.tcp_pos
  - privileged.object_quat
params:
  n_action_steps: 5     # of the H = 10 predicted actions, execute 5 before predicting again
  hidden_dims: [256, 256, 256]
  dropout: 0.0
  loss: l1            # measured: 150 clean demos, 10k steps: l1 62 % held-out success, mse 17 %
  lr: 1.0e-3
