# The documentation site: the README as its home page, the pages of docs/, and the API reference
# (mkdocstrings, from the docstrings under src/). Build: pip install -e ".[docs]" && mkdocs build --strict
site_name: chute
site_description: "Parachute opening dynamics: Potvin's Ideal Parachute Model (IPM)"
docs_dir: docs
site_dir: site
theme:
  name: mkdocs
  navigation_depth: 3
hooks:
  # the README is the home page (index.md), its links re-pointed from the repository root to docs/
  - scripts/mkdocs_hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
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
          paths: [src]
          options:
            # docstring items written "name : type  description" on one line
            # (scripts/griffe_docstrings.py); the chute.api signatures are the source's own
            extensions:
              - scripts/griffe_docstrings.py:SplitItemLines
            docstring_style: numpy
            members_order: source
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            heading_level: 2
nav:
  - Home: index.md
  - Guides:
      - Canopies, sizes and the catalog: canopies.md
      - Riser loads: riser_loads.md
      - FlySight logs: flysight.md
      - The whole opening (sequence model): sequence.md
      - Dispersion and inverse design: dispersion.md
      - The universal map: universal_map.md
      - Classical methods: methods.md
      - Input envelope and hardening: hardening.md
      - The web explorer: serve.md
  - Glossary (names and units): glossary.md
  - API reference:
      - chute.api: api.md
      - chute.scenario: reference/scenario.md
      - chute.simulation: reference/simulation.md
      - chute.core.solve: reference/core_solve.md
      - chute.core.batch: reference/core_batch.md
      - chute.errors: reference/errors.md
