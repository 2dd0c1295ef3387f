# jumpbot's documentation: `make docs` builds it into site/ (`mkdocs build --strict`:
# a broken link or an API reference that does not resolve fails the build, and the test
# suite builds it too, tests/test_docs.py).
site_name: jumpbot
site_description: Dynamics, landing impacts and trajectory-tracking control of planar jumping robots
docs_dir: docs
site_dir: out/docs
strict: true
exclude_docs: |
  hooks/
hooks:
  - docs/hooks/cli_help.py
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Conventions: conventions.md
  - Robot files: robots.md
  - Whole jumps: jumps.md
  - Jump programs: programs.md
  - Planning a jump: planning.md
  - Simulations: simulation.md
  - Landing impacts: impacts.md
  - Tracking control: tracking.md
  - Studies: studies.md
  - Jumps that land over a distribution: jump_design.md
  - The command line: cli.md
  - How it is checked: validation.md
  - A second simulator: crosscheck.md
  - Speed: speed.md
  - Limits: limits.md
  - Architecture: architecture.md
  - API reference: api.md
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - tables
  - toc:
      permalink: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            show_if_no_docstring: false
            filters: ["!^_"]
