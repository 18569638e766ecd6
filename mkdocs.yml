# The pgcad documentation site: `bash scripts/docs.sh` builds it into site/ (mkdocs --strict).
site_name: pgcad
site_description: >-
  A procedural geometry modeling kernel: labelled topology, operations as objects,
  and virtual cities from GIS data.
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest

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
          paths: [python]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            signature_crossrefs: true

# docs/scripts holds the scripts that draw the pictures: not pages.
exclude_docs: |
  scripts/

nav:
  - Home: index.md
  - Guide:
      - Kernel: kernel.md
      - Operations: operations.md
      - Roofs: roofs.md
      - Grammar: grammar.md
      - Cities: city.md
      - Formats: formats.md
      - Viewer: viewer.md
      - Scale: scale.md
      - Architecture: architecture.md
  - Gallery: gallery.md
  - API reference:
      - api/index.md
      - Topology and model: api/topology.md
      - ShapeList and F: api/shapelist.md
      - Operations: api/operations.md
      - Roofs: api/roofs.md
      - Building and IO: api/io.md
      - City: api/city.md
      - Viewer: api/viewer.md
      - Errors: api/errors.md
