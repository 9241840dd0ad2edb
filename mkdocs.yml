# The documentation site: `pip install -r docs/requirements.txt && mkdocs serve` (CI: .ci/docs).
# The guides include README.md's sections (mkdocs-include-markdown-plugin) and the domain pages
# the plugins' READMEs, so each text has one source; the reference is rendered from the
# docstrings by mkdocstrings (static analysis with griffe: nothing is imported).
site_name: GAME — Generational Adversarial MAP-Elites
site_description: Adversarial coevolutionary illumination with plugins
docs_dir: docs
strict: true
exclude_docs: |
  /hooks.py
  /requirements.txt

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

nav:
  - Home: index.md
  - Guides:
      - Running GAME: guides/running.md
      - Variants and baselines: guides/variants.md
      - Analysing runs: guides/analysis.md
      - Reproducing the paper: guides/studies.md
      - Neural policies, any two-player game: guides/neural.md
      - Vision embedding descriptors: guides/vem.md
      - Running on a cluster: guides/dask.md
      - The run store: guides/store.md
      - Python API: guides/python.md
      - Reliability: guides/reliability.md
      - Writing a plugin: guides/plugins.md
      - Layout and benchmarks: guides/development.md
  - Tutorial: tutorial.md
  - Domains:
      - Wrestling: domains/wrestling.md
      - Parabellum: domains/parabellum.md
      - Hearthbreaker: domains/hearthbreaker.md
      - Hearthbreaker cards: domains/hearthbreaker-cards.md
      - PettingZoo games (game-pettingzoo): domains/pettingzoo.md
      - OpenSpiel games (game-openspiel): domains/openspiel.md
      - Vision embeddings (game-clip): domains/clip.md
      - Blotto (the example): domains/blotto.md
  - Reference:
      - reference/index.md
      - Hooks: reference/hooks.md
      - Components: reference/components.md
      - Archives: reference/archives.md
      - Values: reference/values.md
      - Errors: reference/errors.md
      - Runs: reference/runs.md
      - Commands: reference/commands.md
      - game.testing: reference/testing.md
      - game.studies: reference/studies.md
      - game.neural: reference/neural.md

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

hooks:
  - docs/hooks.py

plugins:
  - search
  - include-markdown:
      rewrite_relative_urls: false  # docs/hooks.py maps the READMEs' links to site pages
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [core/src]
          options:
            extensions: [griffe_sphinx]  # the `#:` comments above attributes are their docs
            docstring_style: google
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
