# The documentation site: tutorials, the API reference built from the docstrings, the paper map.
#   pip install -e '.[docs]' && mkdocs build --strict     (the site goes to build/site/)
#   mkdocs serve                                           (live preview on localhost:8000)
site_name: NEAT vs Q-learning
site_description: NEAT and tabular Q-learning written from scratch, compared on a car simulator.
docs_dir: docs
site_dir: build/site
strict: true

theme:
  name: mkdocs
  navigation_depth: 3

nav:
  - Home: index.md
  - Tutorials:
      - 1. A track and a car: tutorials/01-track-and-car.md
      - 2. Tabular Q-learning: tutorials/02-q-learning.md
      - 3. NEAT piece by piece: tutorials/03-neat.md
      - 4. NEAT drives the car: tutorials/04-neat-drives.md
      - 5. Reading the comparison: tutorials/05-reading-the-comparison.md
      - 6. Your own environment: tutorials/06-your-own-environment.md
  - API reference:
      - sim: api/sim.md
      - neatlite: api/neatlite.md
      - qlearn: api/qlearn.md
      - study: api/study.md
  - From the papers to the code: paper-map.md
  - Contracts: CONTRACTS.md
  - Reports:
      - All the studies together: report/summary.md
      - The comparison (progress signals): report/report.md
      - The study's own signals: report-study/report.md
      - "The paper's budgets: equal episodes (--preset paper)": report-paper/report.md
      - "The paper's tables at equal steps": report-paper-steps/report.md
      - The challenge set: report-challenge/report.md
      - Map aspects one at a time: report-aspects/report.md
      - Does the conclusion depend on tuning?: report-sensitivity/report.md

exclude_docs: |
  tutorials/run.py

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              # docstrings document parameters without types (the signature has them), one
              # parameter per line: a renamed or removed parameter fails the build
              warn_missing_types: false
              warn_unknown_params: true
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: true
            filters: ["!^_"]
