site_name: sphflow
site_description: Numba-parallel weakly-compressible SPH with Hydra-configured experiments
repo_name: sphflow
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - search.highlight
    - content.code.copy
hooks:
  - docs/hooks.py
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - The seed paper's wedge: tutorials/wedge.md
      - A thread and size sweep: tutorials/speedup.md
      - Slamming pressure on a forced wedge: tutorials/slamming-pressure.md
      - The dam break against experiment: tutorials/dam-break.md
      - Restart and extend: tutorials/restart.md
      - A sweep on a cluster: tutorials/cluster.md
  - How-to guides:
      - Add a scene: how-to/add-a-scene.md
      - Add an output as a callback: how-to/add-a-callback.md
      - Add a validation case: how-to/add-a-validation-case.md
  - Reference:
      - Configuration: reference/configuration.md
      - Commands: reference/commands.md
      - The data contract: reference/data-contract.md
      - Runs, errors and the guard: reference/runs.md
      - Sweeps and analysis: reference/analysis.md
      - Architecture: reference/architecture.md
  - Theory: theory.md
  - Performance: performance.md
  - Validation: validation/index.md
  - Figures: figures.md
  - The record:
      - record/index.md
      - record/validation.md
      - record/performance.md
      - record/stability-the-guard-and-the-stiff-cases.md
      - record/whole-run-sweeps.md
      - record/the-time-loop-as-a-simulation.md
      - record/the-keel-of-the-wedge.md
      - record/checkpoints-and-restarts.md
      - record/slamming-pressure.md
      - record/time-to-solution.md
      - record/compile-time-and-the-test-suite.md
      - record/variable-resolution.md
      - record/validation-table-2026-12-20.md
