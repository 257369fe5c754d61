# LeRobot ACT at reduced width, trained from scratch on a CPU, on robot state plus object and goal
# positions (ManiSkill-style state observations). Chunk size = curation.horizon.
name: act_small
inputs: state
state_key: observation.state
env_state_keys:
  - privileged.object_pos
  - privileged.object_quat
  - privileged.other_pos
  - privileged.goal_pos
params:
  dim_model: 128
  n_heads: 4
  dim_feedforward: 512
  n_encoder_layers: 2
  n_decoder_layers: 1
  latent_dim: 16
  n_vae_encoder_layers: 2
  lr: 3.0e-4
