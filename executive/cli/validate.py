"""``handlebt validate``: check tree files and report every problem, located, without running anything."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from handlebt.executive.cli.arguments import EXIT_INPUT, EXIT_OK, load
from handlebt.executive.core.diagnostics import InputError


def register(sub: Any) -> None:
    validate = sub.add_parser("validate", help="check tree files and report every problem")
    validate.add_argument("trees", nargs="+", help="tree files")
    validate.set_defaults(handler=validate_command)


def validate_command(args: argparse.Namespace) -> int:
    problems = 0
    for path in args.trees:
        try:
            load(path)
        except InputError as exc:
            problems += len(exc.diagnostics)
            print(exc, file=sys.stderr)
        else:
            print(f"{path}: ok")
    return EXIT_INPUT if problems else EXIT_OK
