site_name: ndfshade
site_description: Paint the microfacet distribution, see it lit — the manual
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
    - search.highlight
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
nav:
  - Home: index.md
  - Using it:
      - The editor: editor.md
      - Command line: cli.md
      - Formats: formats.md
      - glTF export and three.js: export.md
  - How it shades:
      - Theory and references: theory.md
      - The model: model.md
      - Environment lighting: environment.md
      - Tiers and auto: tiers.md
  - Serving it:
      - HTTP API: api.md
      - Limits: limits.md
      - Deployment: deployment.md
  - Measurements: measurements.md
  - Architecture: architecture.md
