# Join a running Ray cluster (`ray start --head` on one machine, `ray start --address=HEAD:6379` on the
# others, or a Slurm allocation): see docs/scaling.md, "Scoring on a Ray cluster". ray.address=ray://HEAD:10001
# for Ray Client from outside the cluster.
defaults:
  - local
  - _self_
address: auto
scoring:
  actors: 8             # e.g. one per client machine x 2; each gets 1/actors of the endpoints' concurrency
  num_cpus: 2
  num_gpus: 0
