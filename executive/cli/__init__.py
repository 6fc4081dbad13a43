"""The programs' front door: the ``handlebt`` command line, one module per command.

Each command module has ``register(subparsers)``, which adds its options and its handler; the
handler does the command's work through the engine (``handlebt.executive.core``) and the other programs, and
prints. ``handlebt.executive.cli.arguments`` holds what the commands share.
"""

from handlebt.executive.cli.main import main

__all__ = ["main"]
