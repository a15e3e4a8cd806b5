# The documentation site: `mkdocs build --strict` (scripts/test.sh builds it, warnings as
# errors) or `mkdocs serve` while writing. MkDocs with Material and mkdocstrings: the pages
# are the Markdown files under docs/ that tests/test_snippets.py runs, the API reference is
# read from the docstrings and the native module's stub (_core.pyi), and the CLI reference
# runs `graspidx --help` (so graspidx must be installed). Why MkDocs: CONTRIBUTING.md.
site_name: graspidx
site_description: Optimal grasp planning for multi-fingered hands with non-dimensionalized composite grasp indices
docs_dir: docs
strict: true
exclude_docs: |
  _build/
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
hooks:
  - docs/_build/hooks.py
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.arithmatex
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            extensions:
              - docs/_build/griffe_roles.py:ReSTRoles
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The method: method.md
  - How-to:
      - Plan a grasp: guide/plan.md
      - Task files: guide/task-files.md
      - Meshes and point clouds: meshes.md
      - Classical quality measures: guide/measures.md
      - The hand emulator: guide/simulation.md
      - Execute in MuJoCo: mujoco.md
      - Dask and clusters: distributed.md
      - Performance tuning: guide/tuning.md
  - Reference:
      - Python API: reference/api.md
      - Command line: reference/cli.md
      - Task-file keys: reference/task-file.md
      - Conventions (the model): model.md
      - Guarantees: guarantees.md
  - Performance: performance.md
  - Architecture: architecture.md
