# Several jobs at once on one machine (Hydra's joblib launcher). Each job's `threads` times
# n_jobs must not exceed the cores: sphflow -m hydra/launcher=parallel threads=1 size=...
# Not for timing sweeps (jobs sharing cores spoil each other's times).
defaults:
  - joblib

n_jobs: 2
