# LeRobot's pi0.5 (the production policy; a GPU path). Weights come from a local pretrained folder or a
# warm HF cache; nothing is downloaded. Chunk size = curation.horizon (10 for LIBERO-Long, 50 on the
# real robot); actions executed per inference <= H.
#   python train.py policy=pi05 policy.params.pretrained=/models/pi05_libero_base
name: pi05
inputs: image              # the dataset's scorer camera (dataset.camera) + robot state
state_key: observation.state
env_state_keys: []
params:
  pretrained: lerobot/pi05_base   # or lerobot/pi05_libero_base, or a local pretrained_model folder; null = random init
  n_action_steps: null            # null = H
  dtype: bfloat16
  gradient_checkpointing: true
  empty_cameras: 0
  freeze_vision_encoder: false
  train_expert_only: false
