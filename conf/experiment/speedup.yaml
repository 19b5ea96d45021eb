# @package _global_
# Speedup against threads and model size (the seed paper's Fig. 3), 3 repeats each, run one
# after another (timing jobs must not share cores). Then: sphflow-analyze speedup <sweep dir>
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      size: small,51800
      threads: 1,2
      repeat: 0,1,2
output:
  progress: "off"
