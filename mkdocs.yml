# The user guide: `make docs` writes the static site to site/ (MkDocs + Material, pinned in
# requirements-docs.lock); warnings, broken links included, fail the build (strict).
site_name: hapsuit
site_description: A wireless wearable haptic data suit for motion capture and dual-arm robot teleoperation
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
exclude_docs: |
  gen/
  tests/
validation:
  nav:
    omitted_files: info
  links:
    not_found: warn
    anchors: warn
    absolute_links: info
    unrecognized_links: warn
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - docs/gen/hooks.py
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            show_source: false
            docstring_style: sphinx
            members_order: source
nav:
  - Home: index.md
  - Using the suit:
      - Getting started: getting-started.md
      - The calibration protocol: calibration.md
      - Processing recordings: processing.md
      - The live pipeline: live.md
      - The dashboard: dashboard.md
      - Recordings and Foxglove: recordings.md
      - Robots: robots.md
      - Other tools (BVH, OpenSim, LSL, Foxglove): other-tools.md
      - Programming by demonstration: pbd.md
      - The user study in MuJoCo: study.md
      - Troubleshooting: troubleshooting.md
  - Building the suit:
      - Bill of materials: build/index.md
      - Wiring: build/wiring.md
      - Flashing a board: build/flashing.md
      - Pairing and checking: build/pairing.md
      - Strap placement: build/straps.md
  - Reference:
      - Command line: cli.md
      - Python API: api.md
      - Formats and protocol:
          - Overview: formats.md
          - spec/README.md
          - spec/session.md
          - spec/protocol.md
          - spec/recording.md
          - spec/dashboard.md
          - spec/haptics.md
          - spec/sim-suit.md
          - spec/pbd.md
      - Architecture: architecture.md
      - Methods: methods.md
      - "hapsuit's attitude filter": orientation-hapsuit.md
      - "The paper's filter as printed": orientation-paper.md
      - Offline processing, step by step: offline-processing.md
      - The MuJoCo subjects: mujoco-subjects.md
