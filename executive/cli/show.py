"""``handlebt show``: a tree's structure, as text or a Graphviz drawing."""

from __future__ import annotations

import argparse
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, load


def register(sub: Any) -> None:
    show = sub.add_parser("show", help="display a tree's structure")
    show.add_argument("tree")
    show.add_argument("--format", choices=("unicode", "dot", "svg", "png"), default="unicode")
    show.add_argument("--output", "-o", help="file to write (svg/png default: NAME.FORMAT)")
    show.add_argument("--ports", action="store_true",
                      help="print the data flow instead: what each node reads from and writes to the blackboard")
    show.set_defaults(handler=show_command)


def show_command(args: argparse.Namespace) -> int:
    tree = load(args.tree)
    if args.ports:
        from handlebt.executive.core.data_flow import describe_flow
        from handlebt.executive.core.registry import default_registry

        print("\n".join(describe_flow(tree.root, default_registry())))
        return EXIT_OK
    from handlebt.executive.core.display import render

    return render(tree, args.format, args.output)
