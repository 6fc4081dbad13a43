"""The ``handlebt`` command line: one module per command, each adding its parser and its handler.

Exit codes: 0 success (every episode succeeded), 1 some episode failed, 2 invalid input,
130/143 interrupted.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence
from typing import Any

from handlebt.executive.cli import (
    bench,
    collect,
    detector,
    export,
    fields,
    import_xml,
    nodes,
    recording,
    results,
    run,
    schema,
    show,
    test,
    train,
    validate,
)
from handlebt.executive.cli.arguments import EXIT_INPUT, EXIT_OK
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.registry import PluginError

COMMANDS = (run, collect, train, bench, results, detector, validate, test, show, export, import_xml, recording,
            schema, nodes, fields)


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="handlebt",
        description="Run YAML behaviour trees that open drawers and doors on a simulated robot.",
    )
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.register(sub)
    return top


def _on_sigterm(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``handlebt`` console script."""
    args = parser().parse_args(argv)
    from handlebt.executive.learning.provenance import record_command

    record_command(list(sys.argv[1:] if argv is None else argv))
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return args.handler(args)
    except (InputError, PluginError) as exc:
        print(exc, file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("handlebt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK
