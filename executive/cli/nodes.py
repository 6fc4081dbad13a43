"""``handlebt nodes``: every node type a tree may name, with its parameters, units, ranges and defaults."""

from __future__ import annotations

import argparse
import json
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK


def register(sub: Any) -> None:
    nodes = sub.add_parser("nodes", help="list every node type with its parameters")
    nodes.add_argument("--json", action="store_true")
    nodes.set_defaults(handler=nodes_command)


def nodes_command(args: argparse.Namespace) -> int:
    from handlebt.executive.core.node_docs import describe_nodes, nodes_as_json

    print(json.dumps(nodes_as_json(), indent=2) if args.json else describe_nodes())
    return EXIT_OK
