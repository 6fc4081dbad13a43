"""``handlebt fields``: the declared fields of a scene block, a sensors block, a faults block or a grasp model file.

The same declarations validate those blocks and files and describe them in the JSON Schema.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK


def register(sub: Any) -> None:
    fields = sub.add_parser("fields", help="list the fields of scene: blocks (per preset), sensors: blocks, faults: "
                                           "blocks or grasp model files")
    fields.add_argument("what", choices=("scenes", "sensors", "faults", "grasp-model"))
    fields.add_argument("--json", action="store_true")
    fields.set_defaults(handler=fields_command)


def declared(what: str) -> dict[str, tuple[Any, ...]]:
    """The declared parameters of ``what``, in groups (one per scene preset)."""
    if what == "scenes":
        from handlebt.executive.simulation import scene_params
        from handlebt.sim.scene_config import PRESETS

        return {f"scene: {{preset: {preset}}}": tuple(scene_params(preset).values()) for preset in PRESETS}
    if what == "sensors":
        from handlebt.executive.simulation import sensor_params

        return {"sensors:": tuple(sensor_params().values())}
    if what == "faults":
        from handlebt.executive.core.faults import FAULTS

        return {"faults:": FAULTS}
    from handlebt.behaviours.model_files import grasp_model_fields

    return {"grasp model file (handlebt train)": tuple(grasp_model_fields().values())}


def fields_command(args: argparse.Namespace) -> int:
    from handlebt.executive.core.node_docs import describe_params, params_as_json

    groups = declared(args.what)
    if args.json:
        print(json.dumps({group: params_as_json(params) for group, params in groups.items()}, indent=2))
    else:
        print("\n\n".join(f"== {group} ==\n" + "\n".join(describe_params(params)) for group, params in groups.items()))
    return EXIT_OK
