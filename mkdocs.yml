site_name: toonvec
site_description: Turn a video of a talking face into a vector cartoon animation.
docs_dir: docs
site_dir: site
exclude_docs: |
  hooks.py
theme:
  name: material
  font: false
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - md_in_html
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [!relative $config_dir]
      check_paths: true
validation:
  links:
    not_found: warn
    anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Formats: formats.md
  - Embedding in a page: embedding.md
  - Face models: models.md
  - Your own face from a photo: photo.md
  - Drawing your own character: drawing.md
  - The voice: voice.md
  - Many clips and Dask: batch.md
  - Tracking and the track file: tracking.md
  - Gallery: gallery.md
  - Reference:
      - Command line: cli.md
      - Python API: api.md
      - Exit codes and errors: errors.md
  - How it works: how-it-works.md
  - Benchmarks: benchmarks.md
