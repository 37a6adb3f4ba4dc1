# Table of contents of the walkerlab book (Jupyter Book 1.x).
format: jb-book
root: intro
parts:
  - caption: Methods
    chapters:
      - file: methods
      - file: walkers
  - caption: The papers
    chapters:
      - file: notebooks/01-2d-3d-transitions
      - file: notebooks/02-normal-forms
      - file: notebooks/03-quasiperiodic-grazing
      - file: notebooks/04-discontinuity-control
      - file: notebooks/05-gait-control
      - file: notebooks/06-musculoskeletal-model
  - caption: Results
    chapters:
      - file: scorecard
      - file: performance
  - caption: Reference
    chapters:
      - file: architecture
      - file: api
