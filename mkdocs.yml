site_name: swarm_env
site_description: A fault-tolerant e-puck swarm simulator behind PettingZoo and Gymnasium
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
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
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Scenarios and controllers: tasks.md
  - Spaces: spaces.md
  - Faults, detection and recovery: faults.md
  - Parts of your own: plugins.md
  - Learning: learning.md
  - The e-puck model: epuck.md
  - Architecture: architecture.md
  - API reference:
      - Simulator: reference/simulator.md
      - Environments: reference/envs.md
      - Configuration: reference/config.md
      - Faults: reference/faults.md
      - Detection and recovery: reference/detection.md
      - Tasks and scenarios: reference/tasks.md
      - Controllers: reference/agents.md
      - Experiments and training: reference/train.md
