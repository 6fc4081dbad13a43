# The docs site, from the checkout's root: `pip install -e '.[docs]'`, then `mkdocs serve` (live) or `mkdocs build --strict` (CI).
# mkdocs-material, as rerun's and ManiSkill's sites: Markdown pages beside the code, API pages from the docstrings
# (mkdocstrings), and the reference pages written from the declarations at build time (mkdocs-gen-files running
# docs/gen_reference.py), so that they cannot drift from the code.
site_name: handlebt
site_description: A behaviour-tree task executive for robots that open drawers and doors by their handles
repo_name: handlebt
docs_dir: docs
strict: true
exclude_docs: |
  gen_reference.py
  examples/
  results/data/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_reference.py
  - mkdocstrings:
      handlers:
        python:
          # griffe reads the sources statically, from handlebt/ (whose links to the layer folders lay the package
          # out as it installs).
          options:
            show_source: false
            show_root_heading: true
            members_order: source
            docstring_style: sphinx
            show_signature_annotations: true
            separate_signature: true

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Your first tree: tutorials/first-tree.md
      - Testing a tree without physics: tutorials/tree-tests.md
      - Your own node: tutorials/your-own-node.md
      - Your own robot: tutorials/your-own-robot.md
      - Your own kitchen: tutorials/kitchen.md
      - Your own furniture: tutorials/your-own-furniture.md
      - Learning where to grasp: tutorials/learning.md
      - Groot2 and BehaviorTree.CPP: tutorials/groot-and-btcpp.md
  - Concepts:
      - The tree format and data flow: concepts/tree-format.md
      - Simulation time: concepts/simulation-time.md
      - What the robot knows, and the referee: concepts/robot-and-referee.md
      - Seeds and splits: concepts/seeds-and-splits.md
      - The skills and how they fail: concepts/skills.md
      - Compliant pulling, pushing and feeling contact: concepts/compliance.md
      - The simulated world: concepts/simulated-world.md
      - Watching a run in rerun: concepts/recordings.md
      - "Reliability: bad input, faults, interruptions": concepts/reliability.md
      - How the code is laid out: concepts/layout.md
  - Reference:
      - Python API: reference/api.md
      - Nodes: reference/nodes.md
      - Command line: reference/cli.md
      - Scenes, faults and model files: reference/fields.md
      - JSON Schema: reference/schema.md
  - Results:
      - results/index.md
      - The shipped trees: results/trees.md
      - "A kitchen: search, cross, open": results/kitchen.md
      - "Two engines: PyBullet and MuJoCo": results/engines.md
      - The paper's table: results/paper.md
      - "Lifelong: learning as it goes": results/lifelong.md
      - Injected faults: results/faults.md
      - Finding handles: results/perception.md
      - Speed: results/speed.md
      - The handle detector: results/detector.md
      - "Costs: workers, recording": results/costs.md
      - "Soak: a thousand episodes": results/soak.md
      - "Hand-measured: the paper's table": results/paper-by-hand.md
      - "Hand-measured: perception": results/perception-by-hand.md
      - "Hand-measured: speed": results/speed-by-hand.md
      - "Hand-measured: the trees, 2026-12-18": results/trees-2026-12-18.md
  - Limitations: limitations.md
  - Changelog: changelog.md
