"""What every command shares: argument types, the options of commands that run episodes, loading a tree.

Use these when adding a command so that its options read and fail like the others' (``--option:
message``, exit 2).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location

if TYPE_CHECKING:
    from handlebt.executive.core.tree_loader import TreeSpec

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


def _whole_number(text: str, lowest: int, below: int | None, rule: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < lowest or (below is not None and value >= below):
        raise argparse.ArgumentTypeError(f"must be {rule}, got {value}")
    return value


def count(text: str) -> int:
    """A whole number ≥ 1 (episodes, workers, steps)."""
    return _whole_number(text, 1, None, "at least 1")


def whole_number_in(lowest: int, highest: int) -> Callable[[str], int]:
    """An argument type: a whole number in [lowest, highest]."""
    def parse(text: str) -> int:
        return _whole_number(text, lowest, highest + 1, f"in [{lowest}, {highest}]")
    return parse


def seed(text: str) -> int:
    return _whole_number(text, 0, 2**31, "in [0, 2^31)")


DEFAULT_GROOT_PORT = 1667
"""Groot2's and BT.CPP's default monitoring port."""


def port(text: str) -> int:
    """A TCP port for a server that also takes the next one (Groot2's publisher)."""
    return _whole_number(text, 1024, 65535, "in [1024, 65535)")


def _positive_number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not 0 < value < 1e6:
        raise argparse.ArgumentTypeError(f"must be a positive {what.removeprefix('a ')}, got {text}")
    return value


def positive(text: str) -> float:
    """A positive number (a pace factor)."""
    return _positive_number(text, "a number")


def seconds(text: str) -> float:
    return _positive_number(text, "a number of seconds")


def assignment(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name.strip(), value


def episode_options(command: argparse.ArgumentParser) -> None:
    """The options of every command that runs episodes of a tree."""
    command.add_argument("tree", help="the tree file (YAML), or a shipped tree's name (open_drawer, open_fridge, ...)")
    command.add_argument("--seed", type=seed, default=0, help="seed of the first episode (default 0)")
    command.add_argument("--scene", metavar="PRESET|FILE", help="run on this scene preset instead (the tree's scene: "
                                                                "block is kept when it names the same preset), or on "
                                                                "the scene a YAML file describes (its scene: block, "
                                                                "or the whole file: your own kitchen)")
    command.add_argument("--scene-set", type=assignment, action="append", default=[], metavar="NAME=VALUE",
                         help="set one of the scene's parameters (repeatable; `handlebt fields scenes` lists them), "
                              "e.g. --scene lever_door --scene-set swing=push")
    command.add_argument("--set", type=assignment, action="append", default=[], metavar="NAME=VALUE",
                         help="set one of the tree's parameters: (repeatable), e.g. --set policy=index")
    command.add_argument("--inject", type=assignment, action="append", default=[], metavar="FAULT=LEVEL",
                         help="inject a fault (repeatable), e.g. --inject detector_miss=0.3; `handlebt fields faults` "
                              "lists them")
    sensors_option(command)
    engine_option(command)
    command.add_argument("--max-sim-time", type=seconds, default=None, metavar="S",
                         help="sim-time limit per episode in seconds (default 120)")


def engine_option(command: argparse.ArgumentParser) -> None:
    """``--engine pybullet|mujoco``: the physics engine the simulated world runs on."""
    from handlebt.executive.simulation import DEFAULT_ENGINE, ENGINES

    command.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                         help="the physics engine: pybullet (the default) or mujoco (the same scenes, robot and "
                              "referee on MuJoCo; pip install 'handlebt[mujoco]')")


def sensors_option(command: argparse.ArgumentParser) -> None:
    """``--sensors realistic|ideal``: the robot's senses (every command that runs the robot or renders its views)."""
    from handlebt.sim.sensors import PROFILES

    command.add_argument("--sensors", choices=PROFILES, default=None,
                         help="the robot's senses: realistic (noisy, holed depth, drifting odometry and force "
                              "readings, as a real robot's; the default) or ideal (exact: an ablation); replaces the "
                              "tree's sensors: block (`handlebt fields sensors`)")


def scene_of(args: argparse.Namespace) -> dict[str, str] | None:
    """``--scene PRESET`` and ``--scene-set NAME=VALUE`` as ``handlebt.run``'s ``scene=`` (None without
    either; without ``--scene`` the parameters are the tree's own preset's)."""
    assignments = getattr(args, "scene_set", None) or []
    if any(name == "preset" for name, _ in assignments):
        raise option_error("--scene-set", "the preset is chosen with --scene PRESET")
    if not args.scene and not assignments:
        return None
    return {**({"preset": args.scene} if args.scene else {}), **dict(assignments)}


def scene_override(args: argparse.Namespace, written: dict[str, Any] | None = None) -> dict[str, Any] | None:
    """``--scene PRESET`` and ``--scene-set NAME=VALUE`` as a scene override of the tree's ``written`` block
    (None without either); an unknown preset, parameter or a bad value is an input error."""
    from handlebt.executive.running import scene_override as override

    scene_of(args)  # the preset is not a parameter
    return override(written or {}, args.scene, list(getattr(args, "scene_set", None) or []), "--scene", "--scene-set")


def load(path: str, overrides: dict[str, str] | None = None) -> TreeSpec:
    """A tree file, or a shipped tree by name (``open_drawer``), validated against the registry and the
    simulator's scenes (InputError if not)."""
    from handlebt.executive.loading import load_tree

    with cli_options({}, {"set": "--set"}):
        return load_tree(path, overrides)


@contextmanager
def cli_options(options: Mapping[str, str], named: Mapping[str, str] = MappingProxyType({})) -> Iterator[None]:
    """Inside: an InputError that names a keyword of the Python API (``record``, ``faults detector_miss``) names
    the command-line option instead (``--record``, ``--inject detector_miss``), for a person at a shell."""
    try:
        yield
    except InputError as exc:
        def renamed(diagnostic: Diagnostic) -> Diagnostic:
            where = diagnostic.location
            keyword, _, name = where.file.partition(" ")
            option = named.get(keyword) if name else options.get(keyword) if where.line == 0 else None
            return diagnostic if option is None else Diagnostic(
                Location(f"{option} {name}" if name else option, where.line, where.column), diagnostic.message)

        raise InputError([renamed(d) for d in exc.diagnostics]) from None


def option_error(option: str, message: str) -> InputError:
    """An error in a command-line option, printed as ``--option: message``."""
    return InputError.at(option, message, line=0)


def open_store(path: str) -> Any:
    """The experience store at ``path`` (created if new); a path that cannot be one is a ``--store`` error."""
    from handlebt.models.experience import ExperienceStore, StoreError

    try:
        return ExperienceStore(path)
    except StoreError as exc:
        raise option_error("--store", str(exc)) from None
