"""``handlebt schema``: the JSON Schema of the tree format (``> handlebt.schema.json``) or of a grasp model file."""

from __future__ import annotations

import argparse
import json
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK


def register(sub: Any) -> None:
    schema = sub.add_parser("schema", help="print the JSON Schema of the tree format (or of a grasp model file)")
    schema.add_argument("--of", choices=("tree", "grasp-model"), default="tree",
                        help="tree: tree and subtree files (default); grasp-model: the files `handlebt train` writes")
    schema.set_defaults(handler=schema_command)


def schema_command(args: argparse.Namespace) -> int:
    if args.of == "grasp-model":
        from handlebt.behaviours.model_files import grasp_model_fields
        from handlebt.executive.core.schema import fields_schema

        print(json.dumps(fields_schema(tuple(grasp_model_fields().values()), "handlebt grasp model"), indent=2))
    else:
        print(json.dumps(project_schema(), indent=2))
    return EXIT_OK


def project_schema() -> dict[str, Any]:
    """The schema of this installation's trees: every registered node, the simulator's scenes and sensors, the
    faults."""
    from handlebt.executive.core.schema import fixtures_schema, tree_schema
    from handlebt.executive.simulation import fixture_params, scene_params, sensor_params
    from handlebt.sim.scene_config import FIXTURE_KINDS, PRESETS

    fixtures = fixtures_schema({kind: tuple(fixture_params(kind).values()) for kind in FIXTURE_KINDS})
    return tree_schema(scenes={preset: tuple(scene_params(preset).values()) for preset in PRESETS},
                       sensors=tuple(sensor_params().values()), nested={"kitchen": {"fixtures": fixtures}})
