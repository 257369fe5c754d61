# Ray on this machine only (started by the run, stopped at its end). For a cluster: ray=cluster.
address: null
local_cpus: null        # CPUs the local Ray may use; null: all
max_restarts: 3         # a lost actor is restarted this many times; its unfinished episodes run again
scoring:
  actors: 2             # scoring actors; each gets 1/actors of curation.concurrency and of vlm.concurrency
  num_cpus: 1
  num_gpus: 0
eval:
  actors: 2
  num_cpus: 1
  num_gpus: 0
