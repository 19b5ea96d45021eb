# SLURM clusters through Hydra's submitit launcher: one job per node share, same configs.
#   sphflow -m hydra/launcher=slurm hydra.launcher.partition=compute threads=16 size=51800,200000
# Set threads to cpus_per_task (null = the cores SLURM gives the job).
defaults:
  - submitit_slurm

partition: null       # your partition
timeout_min: 60       # wall-clock limit per job, minutes
cpus_per_task: 16     # cores per job; match `threads`
tasks_per_node: 1
nodes: 1
mem_gb: 16
array_parallelism: 64 # jobs of the sweep running at once
