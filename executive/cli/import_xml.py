"""``handlebt import``: BehaviorTree.CPP v4 XML (as Groot2 saves it) into handlebt tree files."""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, option_error
from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location


def register(sub: Any) -> None:
    command = sub.add_parser("import", help="read BehaviorTree.CPP v4 XML (Groot2) into handlebt YAML")
    command.add_argument("xml", help="the XML file")
    command.add_argument("--output", "-o", metavar="FILE",
                         help="the main tree's YAML file (default: the XML's name with .yaml); "
                              "subtrees go to subtrees/ beside it")
    command.add_argument("--main", metavar="ID", help="the main tree's ID, when the file has several and does "
                                                       "not say (main_tree_to_execute)")
    command.add_argument("--force", action="store_true", help="overwrite files that already exist")
    command.set_defaults(handler=import_command)


def import_command(args: argparse.Namespace) -> int:
    from handlebt.executive.btcpp.importer import import_tree
    from handlebt.executive.core.tree_loader import load_tree
    from handlebt.executive.simulation import validate_scene, validate_sensors

    imported = import_tree(args.xml, args.output, main=args.main, scene_validator=validate_scene)
    existing = [str(path) for path in imported.files if path.exists()]
    if existing and not args.force:
        raise option_error("--force", f"would overwrite {', '.join(existing)}; pass --force, or choose another "
                                      "--output")
    with tempfile.TemporaryDirectory() as scratch:  # a valid tree, or nothing written
        base = imported.main.parent
        for path, text in imported.files.items():
            staged = Path(scratch) / path.relative_to(base)
            staged.parent.mkdir(parents=True, exist_ok=True)
            staged.write_text(text)
        try:
            load_tree(Path(scratch) / imported.main.name, scene_validator=validate_scene,
                      sensors_validator=validate_sensors)
        except InputError as exc:  # say where the file would have been written
            raise InputError([Diagnostic(Location(d.location.file.replace(scratch, str(base)), d.location.line,
                                                  d.location.column), d.message) for d in exc.diagnostics]) from None
    for path, text in imported.files.items():
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        except OSError as exc:
            raise option_error("--output", f"cannot write {path}: {exc.strerror}") from None
    for note in imported.notes:
        print(f"handlebt: note: {note}", file=sys.stderr)
    written = ", ".join(str(Path(p)) for p in imported.files)
    print(f"wrote {written}; run it with: handlebt run {imported.main}")
    return EXIT_OK
