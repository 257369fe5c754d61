# LeRobot ACT on the dataset's cameras plus robot state: the policy for a lab's own recordings (no
# simulator state). Camera names, image sizes (any H x W), fps and the state/action widths are read from
# the dataset's metadata. Chunk size = curation.horizon; actions executed per inference <= H.
# These sizes are a CPU smoke setting (a few seconds for train.steps=20 at batch 8 on small images) with a
# ResNet-18 backbone from random init: nothing is downloaded. On a GPU raise the width (LeRobot's ACT
# defaults: dim_model 512, n_heads 8, dim_feedforward 3200, n_encoder_layers 4, n_vae_encoder_layers 4,
# latent_dim 32) and set a backbone, e.g.
#   python train.py policy=act policy.params.dim_model=512 policy.params.dim_feedforward=3200 \
#     policy.params.pretrained_backbone_weights=ResNet18_Weights.IMAGENET1K_V1 policy.params.lr=1e-5
# (torchvision then loads those weights from its cache, or downloads them where the machine can).
name: act
inputs: image
cameras: all               # every camera of the dataset; null = dataset.camera; or [observation.images.wrist, ...]
state_key: observation.state
env_state_keys: []         # real data has no simulator state
params:
  n_action_steps: null     # null = H
  dim_model: 64
  n_heads: 4
  dim_feedforward: 256
  n_encoder_layers: 2
  n_decoder_layers: 1
  latent_dim: 16
  n_vae_encoder_layers: 1
  vision_backbone: resnet18
  pretrained_backbone_weights: null   # random init; a torchvision weights name on a GPU machine
  lr: 1.0e-4
  lr_backbone: 1.0e-4      # null = lr
  device: null             # null = cuda when available, else cpu
