"""``handlebt show``: a tree's structure, as text or a Graphviz drawing."""

from __future__ import annotations

import argparse
from typing import Any

from executive.cli.arguments import load


def register(sub: Any) -> None:
    show = sub.add_parser("show", help="display a tree's structure")
    show.add_argument("tree")
    show.add_argument("--format", choices=("unicode", "dot", "svg", "png"), default="unicode")
    show.add_argument("--output", "-o", help="file to write (svg/png default: NAME.FORMAT)")
    show.set_defaults(handler=show_command)


def show_command(args: argparse.Namespace) -> int:
    from executive.core.display import render

    return render(load(args.tree), args.format, args.output)
