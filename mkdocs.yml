# The user's guide: the pages under docs/, the README as the home page, and an
# API reference from the docstrings.  pip install -e ".[docs]"; mkdocs serve
# (or mkdocs build --strict, which tests/test_docs.py runs).
site_name: steerbench
site_description: The reproducible pipeline of the STEER paper on learning from human interventions
docs_dir: docs
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
# docs/hooks.py: README.md is the home page, and repository files that the
# pages link to outside docs/ (../figures/fig5.png, ../LICENSE) are part of the site.
hooks:
  - docs/hooks.py
exclude_docs: |
  /hooks.py
  /griffe_docstrings.py
# --strict also fails on a page missing from the nav and on a link to a heading
# that does not exist.
validation:
  nav:
    omitted_files: warn
  links:
    anchors: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - User's guide:
      - Tasks, scripted experts, demonstrations: tasks.md
      - RLPD experts: experts.md
      - Simulated humans: humans.md
      - Intervention data (synthetic panel), Table 1, collecting: human_data.md
      - The runs and the algorithms: runs.md
      - Reproduction, Fig. 5, Fig. 10: reproduction.md
      - Statistics: statistics.md
      - Scales and clusters: scales.md
      - Slurm, tested: cluster.md
  - Shipped results (lite):
      - What ships: ../shipped/README.md
      - Headline numbers: ../figures/headline.md
      - Table 1: ../figures/table1.md
      - Stagnation candidates: ../figures/human_candidates.md
      - Table 3: ../figures/table3.md
      - Table 4: ../figures/table4.md
      - Fig. 2: ../figures/fig2.md
      - Fig. 3: ../figures/fig3.md
      - Fig. 4: ../figures/fig4.md
      - Fig. 5: ../figures/fig5.md
      - Fig. 6: ../figures/fig6.md
      - Fig. 7: ../figures/fig7.md
      - Fig. 10: ../figures/fig10.md
      - Fig. 11: ../figures/fig11.md
      - Fig. 12: ../figures/fig12.md
      - Fig. 13: ../figures/fig13.md
      - Fig. 14: ../figures/fig14.md
      - Fig. 15: ../figures/fig15.md
      - Fig. 16: ../figures/fig16.md
      - Fig. 18: ../figures/fig18.md
      - Fig. 19: ../figures/fig19.md
  - Development:
      - Architecture: architecture.md
      - Layout: layout.md
      - Benchmarks: benchmarks.md
      - Evaluation cost: benchmarks/evaluation_cost.md
      - Paper-scale cost: benchmarks/paper_cost.md
      - Software and licenses: software.md
      - API reference: api.md
  - Lab notebook:
      - Lite expert recipes: expert_recipes.md
      - Lift expert training log: expert_training_log.md
      - Three-task grid plan: grid_plan.md
      - Why some learners do not learn: diagnosis.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            # docs/griffe_docstrings.py: the docstrings' reST roles and simple
            # tables as Markdown (the path is relative to the repository root).
            extensions:
              - docs/griffe_docstrings.py:SphinxMarkup
            # The docstrings are prose with reStructuredText markup (``code``,
            # :func:`name`); they have no Args:/Returns: sections to parse.
            docstring_style: sphinx
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            show_source: false
            show_signature_annotations: true
