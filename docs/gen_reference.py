"""Write the generated pages into the docs site at build time (run by mkdocs-gen-files).

The reference pages come from handlebt's own declarations (:mod:`handlebt.executive.reference`: the node
registry, the CLI's argument parser, the scene, fault and model-file fields, the JSON Schema); each results
page from its measurements in ``docs/results/data`` (:mod:`handlebt.executive.results`).
"""

import shutil
from pathlib import Path

import mkdocs_gen_files

from handlebt.executive.reference import reference_pages
from handlebt.executive.results import TABLES, render

ROOT = Path(__file__).resolve().parent.parent
SOURCES = ROOT / "build" / "api-sources" / "handlebt"  # the package as installed, for the API pages (mkdocs.yml)
shutil.rmtree(SOURCES, ignore_errors=True)
SOURCES.mkdir(parents=True)
for entry in (ROOT / "handlebt").glob("*.py"):
    shutil.copy(entry, SOURCES / entry.name)  # a copy: griffe would follow a link back to handlebt/, without the layers
for layer in ("executive", "behaviours", "models", "sim"):
    (SOURCES / layer).symlink_to(ROOT / layer, target_is_directory=True)

pages = {**reference_pages(), **{f"results/{name}.md": render(table) for name, table in TABLES.items()}}
for path, text in pages.items():
    with mkdocs_gen_files.open(path, "w") as page:
        page.write(text)
