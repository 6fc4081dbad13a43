"""``handlebt schema``: the JSON Schema of the tree format, for editors (``> handlebt.schema.json``)."""

from __future__ import annotations

import argparse
import json
from typing import Any

from executive.cli.arguments import EXIT_OK


def register(sub: Any) -> None:
    schema = sub.add_parser("schema", help="print the JSON Schema of the tree format")
    schema.set_defaults(handler=schema_command)


def schema_command(args: argparse.Namespace) -> int:
    print(json.dumps(project_schema(), indent=2))
    return EXIT_OK


def project_schema() -> dict[str, Any]:
    """The schema of this installation's trees: every registered node, the simulator's scenes, the faults."""
    from executive.core.schema import tree_schema
    from executive.simulation import scene_params
    from sim.scene_config import PRESETS

    return tree_schema(scenes={preset: tuple(scene_params(preset).values()) for preset in PRESETS})
