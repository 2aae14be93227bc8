# The documentation site: `mkdocs build --strict` (pip install -e ".[docs]"), checked in CI by
# tests/test_docs.py. The gallery runs its examples at build time (docs/hooks.py).
site_name: symrotor
site_description: Dynamics of rotor-bearing systems with cracked shafts
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks.py
nav:
  - Home: index.md
  - Using symrotor: usage.md
  - Bearings from their geometry: bearings.md
  - The cracked element: derivation.md
  - Generated kernels: codegen.md
  - Reduction: reduction.md
  - Diagnostics: diagnostics.md
  - Crack detection: detection.md
  - Validation: validation.md
  - Gallery: gallery.md
  - API reference: api.md
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
markdown_extensions:
  - tables
  - toc:
      permalink: true
