"""The reference pages of the docs site, written from the declarations themselves, so they cannot drift.

Use ``reference_pages`` to get every page (``path -> markdown``): each node type from the registry,
each command and option from the CLI's argument parser, each scene, fault and model-file field from its
declaration, and the JSON Schema. ``docs/gen_reference.py`` writes them into the site at build time;
``handlebt`` itself needs none of this at run time.
"""

from __future__ import annotations

import argparse
import json

from handlebt.executive.core.params import REQUIRED, Param
from handlebt.executive.core.registry import NodeType, Registry, default_registry


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _range(p: Param) -> str:
    if p.choices:
        return ", ".join(f"`{c}`" for c in p.choices)
    if p.minimum is None and p.maximum is None:
        return ""
    low = "" if p.minimum is None else f"{p.minimum:g}"
    high = "" if p.maximum is None else f"{p.maximum:g}"
    return f"[{low}, {high}]"


def _default(p: Param) -> str:
    if p.default is REQUIRED:
        return "**required**"
    return f"`{json.dumps(p.default)}`" if not isinstance(p.default, str) else f"`{p.default}`"


def params_table(params: tuple[Param, ...], directions: bool = True) -> str:
    """A markdown table of declared parameters: name, type, default, unit, range, (direction), description."""
    if not params:
        return "_No parameters._\n"
    header = "| name | type | default | unit | range | " + ("direction | " if directions else "") + "description |"
    rule = "|---|---|---|---|---|" + ("---|" if directions else "") + "---|"
    rows = [header, rule]
    for p in params:
        kind = p.type + (f" ({p.value_type})" if p.value_type else "") + (", or null" if p.nullable else "")
        drawn = f" Drawn from [{p.drawn[0]:g}, {p.drawn[1]:g}] when not written." if p.drawn else ""
        blackboard = "" if p.blackboard or p.direction == "out" else " Not from the blackboard."
        direction = ("out: the key it writes" if p.direction == "out" else "in") if directions else ""
        rows.append(f"| `{p.name}` | {_cell(kind)} | {_cell(_default(p))} | {_cell(p.unit or '')} | "
                    f"{_cell(_range(p))} | " + (f"{direction} | " if directions else "")
                    + f"{_cell(p.description + drawn + blackboard)} |")
    return "\n".join(rows) + "\n"


def _shape(node_type: NodeType) -> str:
    return {"composite": "A composite: it takes `children: [...]`.", "decorator": "A decorator: it takes `child: ...`.",
            "leaf": "A leaf."}[node_type.kind]


def nodes_page(registry: Registry | None = None) -> str:
    """Every node type a tree may name, by category, with its parameters."""
    registry = registry or default_registry()
    by_category: dict[str, list[NodeType]] = {}
    for node_type in registry:
        by_category.setdefault(node_type.category, []).append(node_type)
    lines = ["# Nodes", "",
             "Every node type a tree may name, generated from the node registry (the declarations beside each "
             "node's code; `handlebt nodes` prints the same). A parameter written as `\"{key}\"` is read from the "
             "blackboard when the node runs; an `out` parameter names the blackboard key the node writes. Every "
             "node also takes `name:`, a label for logs, displays and recordings.", ""]
    for category in sorted(by_category):
        lines += [f"## {category}", ""]
        for node_type in by_category[category]:
            writes = f" Also writes: {', '.join(f'`{k}`' for k in node_type.writes)}." if node_type.writes else ""
            lines += [f"### `{node_type.name}`", "", node_type.summary, "", f"*{_shape(node_type)}*{writes}", "",
                      params_table(node_type.params)]
    return "\n".join(lines)


def fields_page() -> str:
    """The fields of ``scene:`` blocks (per preset), ``faults:`` blocks and grasp model files."""
    from handlebt.executive.cli.fields import declared

    lines = ["# Scenes, sensors, faults and model files", "",
             "The fields a tree's `scene:`, `sensors:` and `faults:` blocks and a grasp model file may hold, "
             "generated from their declarations (`handlebt fields scenes|sensors|faults|grasp-model` prints the "
             "same). A scene field that is not written is drawn from its range by the episode's seed where it says "
             "so, else takes its default. A sensors field that is not written takes its profile's value (the "
             "defaults below are the realistic profile's; in the ideal profile every sense is exact).", ""]
    for what, title in (("scenes", "Scenes"), ("sensors", "Sensors"), ("faults", "Faults"),
                        ("grasp-model", "Grasp model files")):
        lines += [f"## {title}", ""]
        for group, params in declared(what).items():
            lines += [f"### `{group}`", "", params_table(tuple(params), directions=False)]
    return "\n".join(lines)


def _options(parser: argparse.ArgumentParser) -> list[str]:
    rows = ["| option | what it does |", "|---|---|"]
    for action in parser._actions:  # argparse keeps its declarations here; there is no public accessor
        if isinstance(action, argparse._HelpAction | argparse._SubParsersAction):
            continue
        names = ", ".join(f"`{name}`" for name in action.option_strings) or f"`{action.dest}`"
        metavar = action.metavar or (action.dest.upper() if action.option_strings and action.nargs != 0 else "")
        choices = f" One of: {', '.join(map(str, action.choices))}." if action.choices else ""
        default = (f" Default: `{action.default}`." if action.option_strings and action.default not in
                   (None, False, [], argparse.SUPPRESS) and "default" not in (action.help or "") else "")
        argument = f" `{metavar}`" if action.option_strings and metavar else ""
        rows.append(f"| {names}{argument} | {_cell((action.help or '') + choices + default)} |")
    return rows


def cli_page(parser: argparse.ArgumentParser | None = None) -> str:
    """Every command and option of ``handlebt``, from its argument parser."""
    if parser is None:
        from handlebt.executive.cli.main import parser as make_parser

        parser = make_parser()
    lines = ["# Command line", "", "Generated from `handlebt`'s argument parser (`handlebt COMMAND --help` prints "
             "the same). Exit codes: 0 every episode succeeded, 1 some episode failed, 2 invalid input (every "
             "problem printed as `file:line:col: message`), 130/143 interrupted.", ""]
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {choice.dest: choice.help for choice in commands._choices_actions}
    for name, command in commands.choices.items():
        lines += [f"## `handlebt {name}`", "", f"{helps.get(name) or ''}", "", "```text",
                  command.format_usage().strip(), "```", ""]
        subcommands = [a for a in command._actions if isinstance(a, argparse._SubParsersAction)]
        lines += [*_options(command), ""]
        for group in subcommands:
            inner = {choice.dest: choice.help for choice in group._choices_actions}
            for sub_name, sub in group.choices.items():
                lines += [f"### `handlebt {name} {sub_name}`", "", f"{inner.get(sub_name) or ''}", "", "```text",
                          sub.format_usage().strip(), "```", "", *_options(sub), ""]
    return "\n".join(lines)


def schema_page() -> str:
    """How to use the tree format's JSON Schema, with the schema beside it."""
    return "\n".join([
        "# JSON Schema", "",
        "The tree format's JSON Schema (draft 2020-12), generated from the node registry and the scene and fault "
        "declarations: [handlebt.schema.json](handlebt.schema.json). The same file ships beside the trees "
        "(`trees/handlebt.schema.json`, and in the wheel); `handlebt schema` prints it, and "
        "`handlebt schema --of grasp-model` the schema of a grasp model file.", "",
        "Point an editor's YAML language server at it with a modeline on a tree's first line:", "",
        "```yaml", "# yaml-language-server: $schema=handlebt.schema.json", "```", "",
        "It gives completion and inline checks; `${param}` and `{key}` are accepted wherever a value may be "
        "written. A standard validator (the `jsonschema` package, say) accepts every shipped tree and subtree.", ""])


def reference_pages() -> dict[str, str]:
    """Every generated page, by its path in the site."""
    from handlebt.executive.cli.schema import project_schema

    return {"reference/nodes.md": nodes_page(), "reference/fields.md": fields_page(),
            "reference/cli.md": cli_page(), "reference/schema.md": schema_page(),
            "reference/handlebt.schema.json": json.dumps(project_schema(), indent=2) + "\n"}
