# Bring your own LeRobotDataset v3 (convert older ones with LeRobot's converter:
#   python -m lerobot.scripts.convert_dataset_v21_to_v30 --repo-id=...).
# Example: python train.py dataset=lerobot dataset.datasets.0.root=/data/my_rollouts
#   dataset.camera=observation.images.front dataset.outcome.kind=table dataset.outcome.table=/data/labels.csv
name: lerobot
camera: observation.images.main   # the camera the scorers see (the paper uses the main camera only)
references: from_demos   # curation=ars_ref: images from the demo set; or a references file (ars/agent/references.py)
datasets:
  - name: rollouts
    repo_id: local/rollouts
    root: ???
    source: rollout               # demo | rollout | table (per-episode 'source' column of outcome.table)
outcome:
  kind: feature                   # none | feature (per-frame, last frame > 0.5) | table (per episode)
  feature: next.success
  table: ars_episodes.parquet     # parquet or csv with episode_index and `column`; relative to the dataset root
  column: outcome                 # success|failure or boolean
build:
  kind: none
