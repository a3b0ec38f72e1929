# The documentation site: `.venv/bin/pip install -e '.[docs]' && .venv/bin/mkdocs serve`.
# CI builds it with --strict (.ci/run), so a broken link or API reference fails the build.
site_name: teabot
site_description: A simulated dual-arm ABB YuMi learns to make tea from partly wrong demonstrations (R-MaxEnt).
docs_dir: docs
site_dir: site
strict: true

# The home page (docs/index.md) is README.md, its links made relative to docs/.
hooks:
  - scripts/mkdocs_readme_hook.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Using it:
      - Running it: running.md
      - The scene: scene.md
      - Actions: actions.md
      - Demonstrations: demonstrations.md
      - The recording: recording.md
      - Learning environments: environments.md
      - "Curation: scoring against the labels": curation.md
  - Learning:
      - Learning: learning.md
      - Detection and the field: detection.md
      - "Detection on procedures: generated and recorded": procedures.md
      - "Fig. 8": fig8.md
      - Classic control: classic-control.md
      - Sweeps: sweeps.md
      - Plugging in a learner: learners.md
  - Engineering:
      - Layout: layout.md
      - Architecture: ARCHITECTURE.md
      - The task contract: task.md
      - The YuMi: yumi.md
      - Reliability: reliability.md
      - Tests and benchmarks: tests.md
      - Versions: versions.md
  - Benchmarks:
      - benchmarks/index.md
      - benchmarks/2026-12-14-bench-sim.md
      - benchmarks/2026-12-14-bench-demos.md
      - benchmarks/2026-12-14-bench-episode.md
      - benchmarks/2026-12-14-classic-fit-times.md
      - benchmarks/2026-12-16-bench-learners.md
      - benchmarks/2026-12-16-bench-reliability.md
      - benchmarks/2026-12-16-bench-sweep.md
      - benchmarks/2026-12-16-fig8-sim-sweep.md
      - benchmarks/2026-12-16-bench-run.md
      - benchmarks/2026-12-16-bench-envs.md
      - benchmarks/2026-12-23-bench-reliability.md
      - benchmarks/2026-12-23-bench-reliability-held.md
      - benchmarks/2026-12-23-bench-envs.md
      - benchmarks/2026-12-23-procedure-detection.md
      - benchmarks/2026-12-23-recorded-procedures.md
      - benchmarks/2026-12-23-procedure-detection-fresh-seeds.md
      - benchmarks/2026-12-23-procedure-detection-late.md
      - benchmarks/2026-12-24-procedure-detection-everyone.md
      - benchmarks/2026-12-24-procedure-shapes.md
      - benchmarks/2026-12-24-bench-steps.md
  - API reference:
      - api/index.md
      - tasks: api/tasks.md
      - learners: api/learners.md
      - teabot: api/teabot.md
