# sphflow: the defaults of every run. Every key is described in the schema (sphflow/config.py),
# from which docs/reference/configuration.md is generated.
defaults:
  - sphflow_schema
  - scene: wedge
  - solver: wcsph
  - _self_

threads: null      # Numba threads; null: all cores (more than the cores is allowed, with a warning)
size: small        # tiny (~2,000) | small (~10,000) | medium (51,800) | large (~200,000) | a particle count
t_end: null        # physical end time in s; null: the scene's default
repeat: 0          # repetition index for timing sweeps (sphflow -m repeat=0,1,2 ...); changes nothing else
resume: null       # a run directory to continue from its checkpoint.nc; true in a sweep (-m): resume every job
output:
  dt: null         # physical time between particle snapshots in s; null: the scene's default
  series_stride: 1 # steps between samples in series.nc
  progress: auto   # auto (bar on a terminal, else log lines) | bar | log | off
  checkpoint_minutes: 10  # wall-clock minutes between checkpoints (and one at the end); 0: none
  surface_dt: null # s between records of surface.nc (scenes with a body); null: the scene's default
  precision: double  # particles.nc fields: double | single (half the size)
  compression: 0   # particles.nc: netCDF4 zlib level, 0 (off) to 9
guard:             # stability guard, checked every step (a breach stops the run: status unstable)
  rho_band: 0.2    # fluid density within rho0 (1 +- rho_band)
  max_move: 0.5    # cells (of 2h) a particle may move in one step
  dt_floor: 0.001  # dt above dt_floor * h / c0
  energy_growth: 0.5  # total energy may grow by at most this x the largest kinetic energy

hydra:
  run:
    dir: ${sphflow_dir:runs/%Y-%m-%d/%H-%M-%S}            # runs/<date>/<time>[_2, _3 if taken]
  sweep:
    dir: ${sphflow_dir:runs/multirun/%Y-%m-%d/%H-%M-%S}   # runs/multirun/<date>/<time>[_2, ...]
    subdir: ${hydra.job.num}
  job:
    name: sphflow
    chdir: false
  help:
    app_name: sphflow
    header: |-
      sphflow: weakly-compressible SPH experiments (Numba core, Hydra configs).

      Usage: sphflow [key=value ...]            one run into runs/<date>/<time>/
             sphflow -m key=a,b [key=c,d ...]   a sweep into runs/multirun/<date>/<time>/<job>/
      Examples: sphflow scene=hydrostatic size=tiny
                sphflow -m threads=1,2 size=small,51800
    footer: |-
      Named sweeps: sphflow +experiment=NAME (the experiment group above).
      Validation: sphflow-validate [CASE ...] [--tier quick|full]; figures: sphflow-analyze.
      Every key's meaning: docs/reference/configuration.md (mkdocs serve); the files and their
      variables: docs/reference/data-contract.md.
      Hydra's own options: sphflow --hydra-help
    template: |-
      ${hydra.help.header}

      == Configuration groups ==
      Choose one option of each group with group=option (e.g. scene=hydrostatic)

      $APP_CONFIG_GROUPS

      == Config (the defaults) ==
      Override anything with key=value (e.g. solver.cfl=0.2 output.dt=0.05)

      $CONFIG

      ${hydra.help.footer}
