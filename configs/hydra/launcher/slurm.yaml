# Slurm through Hydra's submitit launcher: python train.py -m seed=0,1,2 hydra/launcher=slurm
# Adjust partition, time and resources to your cluster (one GPU per seed for pi05 runs).
defaults:
  - submitit_slurm

timeout_min: 720
nodes: 1
tasks_per_node: 1
gpus_per_node: 1
cpus_per_task: 8
mem_gb: 64
partition: null
array_parallelism: 8
