"""``handlebt results``: measure a results table by running its commands, or print its page from what they gave."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, cli_options, count


def register(sub: Any) -> None:
    from handlebt.executive.results import DATA, TABLES

    results = sub.add_parser("results", help="the docs' results tables: measure one (run its commands), or print "
                                              "its page")
    actions = results.add_subparsers(dest="action", required=True, metavar="ACTION")
    measure = actions.add_parser("measure", help="run a table's commands and keep their JSON (with the command, "
                                                 "date, machine and commit) for its page")
    measure.add_argument("table", choices=sorted(TABLES), help="the table")
    measure.add_argument("--row", action="append", metavar="ROW", help="only this row (repeatable; the others "
                                                                      "keep what they had)")
    measure.add_argument("--workers", type=count, default=1, help="commands run at a time (default 1; timings are "
                                                                   "fairer alone)")
    measure.add_argument("--data", default=str(DATA), metavar="DIR", help=f"where the JSON is kept (default {DATA})")
    measure.set_defaults(handler=measure_command)
    page = actions.add_parser("page", help="print a table's page (Markdown) from its measurements")
    page.add_argument("table", choices=sorted(TABLES), help="the table")
    page.add_argument("--data", default=str(DATA), metavar="DIR", help=f"where the JSON is kept (default {DATA})")
    page.set_defaults(handler=page_command)


def measure_command(args: argparse.Namespace) -> int:
    from handlebt.executive.results import TABLES, measure

    with cli_options({"row": "--row"}):
        written = measure(TABLES[args.table], Path(args.data), args.workers, args.row,
                          progress=lambda line: print(line, file=sys.stderr, flush=True))
    print(f"wrote {written}; the page: handlebt results page {args.table} (or build the docs)")
    return EXIT_OK


def page_command(args: argparse.Namespace) -> int:
    from handlebt.executive.results import TABLES, render

    print(render(TABLES[args.table], Path(args.data)), end="")
    return EXIT_OK
