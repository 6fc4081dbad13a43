"""``handlebt export``: a tree as BehaviorTree.CPP v4 XML, for Groot2 and BT.CPP's factory."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, option_error
from handlebt.executive.loading import tree_path


def register(sub: Any) -> None:
    export = sub.add_parser("export", help="write a tree as BehaviorTree.CPP v4 XML (Groot2 opens it)")
    export.add_argument("tree", help="the tree file (YAML), or a shipped tree's name")
    export.add_argument("--output", "-o", metavar="FILE", help="the XML file to write (default: print it)")
    export.set_defaults(handler=export_command)


def export_command(args: argparse.Namespace) -> int:
    from handlebt.executive.btcpp.export import export_tree
    from handlebt.executive.simulation import validate_scene, validate_sensors

    xml = export_tree(tree_path(args.tree), scene_validator=validate_scene, sensors_validator=validate_sensors)
    if args.output is None:
        sys.stdout.write(xml)
        return EXIT_OK
    output = Path(args.output)
    try:
        output.parent.mkdir(parents=True, exist_ok=True)
        output.write_text(xml)
    except OSError as exc:
        raise option_error("--output", f"cannot write {output}: {exc.strerror}") from None
    print(f"wrote {output} (open it in Groot2, or load it with BehaviorTree.CPP's factory)")
    return EXIT_OK
