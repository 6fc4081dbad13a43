"""Write the generated pages into the docs site at build time (run by mkdocs-gen-files).

The reference pages come from handlebt's own declarations (:mod:`handlebt.executive.reference`: the node
registry, the CLI's argument parser, the scene, fault and model-file fields, the JSON Schema); each results
page from its measurements in ``docs/results/data`` (:mod:`handlebt.executive.results`).
"""

from pathlib import Path

import mkdocs_gen_files

from handlebt.executive.reference import reference_pages
from handlebt.executive.results import TABLES, render

DATA = Path(__file__).resolve().parent / "results" / "data"  # wherever mkdocs is started from
pages = {**reference_pages(), **{f"results/{name}.md": render(table, DATA) for name, table in TABLES.items()}}
for path, text in pages.items():
    with mkdocs_gen_files.open(path, "w") as page:
        page.write(text)
