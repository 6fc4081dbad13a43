"""Running a tree on the simulated robot: the one wiring of world, recorder, replay log, Groot2, learner and runner.

Use ``run`` (``handlebt.run``) to run episodes of a tree from Python (a notebook, a test, another
program), ``collect`` (``handlebt.collect``) to run many and append each to an experience store.
``handlebt run`` and ``handlebt collect`` are thin shells over them: ``RunReport.to_json()`` is what
``handlebt run --json`` prints for the same arguments. Every input is checked before anything starts;
a bad one raises ``InputError`` naming the keyword
(``faults detector_miss: ...``), and whatever was opened is closed whatever happens.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import sys
import uuid
from collections.abc import Callable, Mapping
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location, suggestion
from handlebt.executive.core.faults import FAULTS_BY_NAME, active
from handlebt.executive.core.params import check_assignments
from handlebt.executive.core.runner import DEFAULT_MAX_SIM_TIME, EpisodeResult, run_episodes
from handlebt.executive.core.tree_loader import TreeSpec, file_safe
from handlebt.executive.loading import TreeSource, as_written, load_tree, tree_path
from handlebt.models.task import GraspAttempt, agreement

if TYPE_CHECKING:
    from handlebt.executive.core.observer import Observer
    from handlebt.executive.core.world import World, WorldFactory
    from handlebt.executive.learning.lifelong import LifelongLearner, Refit
    from handlebt.models.experience import ExperienceStore

MAX_SEED = 2**31


def default_recording(tree: TreeSpec, seed: int) -> Path:
    """Where ``handlebt run`` records a tree when not told: ``runs/TREE-SEED.rrd`` (``record=True`` here)."""
    return Path("runs") / f"{file_safe(tree.name)}-{seed}.rrd"


@dataclass(frozen=True)
class EpisodeDone:
    """What ``run`` tells its ``on_episode`` callback after each episode, to show progress.

    ``refit`` is the lifelong learner's refit after it (None without ``learn``, or while the store holds
    too few successes to fit; ``learning`` says which).
    """

    index: int
    total: int
    result: EpisodeResult
    learning: bool = False
    refit: Refit | None = None

    def line(self) -> str:
        """One line for a person, as ``handlebt run`` prints it."""
        learned = ""
        if self.learning:
            learned = (f"  | model: {self.refit.successes} successes of {self.refit.attempts} attempts, spread "
                       f"x{self.refit.scale:.2f}" if self.refit else "  | model: too few successes yet, sampling "
                                                                     "uniformly")
        return f"episode {self.index + 1}/{self.total} {self.result.summary()}{learned}"


class _Tally:
    """What every report of episodes says: how many succeeded, and the rate."""

    episodes: list[EpisodeResult]

    @property
    def succeeded(self) -> int:
        """How many episodes succeeded (the tree's root returned SUCCESS)."""
        return sum(r.succeeded for r in self.episodes)

    @property
    def success_rate(self) -> float:
        return self.succeeded / len(self.episodes) if self.episodes else 0.0


@dataclass
class RunReport(_Tally):
    """The result of ``run``: every episode, and the run's rates.

    ``episodes`` are in seed order; ``recording`` is the rerun file written (None: none), and
    ``recording_parts`` every file of it, ``recording`` first (a long run is recorded in parts); ``faults`` the
    faults set away from their defaults; ``learning`` the lifelong learner's account (``learn=``).
    """

    tree: str
    episodes: list[EpisodeResult]
    recording: Path | None = None
    faults: dict[str, Any] = field(default_factory=dict)
    learning: dict[str, Any] | None = None
    recording_parts: list[Path] = field(default_factory=list)

    @property
    def first_attempt_rate(self) -> float:
        """The share of episodes whose first grasp attempt opened the mechanism (the referee's verdict)."""
        first = sum(r.report is not None and bool(getattr(r.report, "first_attempt_opened", False))
                    for r in self.episodes)
        return first / len(self.episodes) if self.episodes else 0.0

    @property
    def mean_attempts(self) -> float:
        return sum(r.attempts for r in self.episodes) / len(self.episodes) if self.episodes else 0.0

    @property
    def attempts(self) -> list[GraspAttempt]:
        """Every grasp attempt of every episode, each with the robot's verdict (``judged``) and the referee's
        (``outcome``)."""
        return [a for r in self.episodes for a in getattr(r.report, "grasps", ())]

    @property
    def agreement(self) -> float | None:
        """How often the robot's verdict was the referee's, over every attempt (None: no attempt)."""
        return agreement(getattr(r, "report", None) for r in self.episodes)

    def to_json(self) -> dict[str, Any]:
        """The report as ``handlebt run --json`` prints it."""
        return {"tree": self.tree, "episodes": [r.to_json() for r in self.episodes],
                "success_rate": self.success_rate, "first_attempt_rate": self.first_attempt_rate,
                "mean_attempts": self.mean_attempts, "agreement": self.agreement,
                "recording": str(self.recording) if self.recording else None,
                "recording_parts": [str(part) for part in self.recording_parts], "faults": self.faults,
                **({"learning": self.learning} if self.learning is not None else {})}

    def summary(self) -> str:
        """One line for a person: how many episodes succeeded, and how the grasps went."""
        total = len(self.episodes)
        first = round(self.first_attempt_rate * total)
        grasping = (f"; the first grasp attempt opened it in {first}/{total}; {self.mean_attempts:.1f} attempts per "
                    "episode") if self.mean_attempts else ""
        return f"{self.tree}: {self.succeeded}/{total} episodes succeeded ({self.success_rate:.0%}){grasping}"


def scene_override(written: Mapping[str, Any], preset: str | None, assignments: list[tuple[str, str]],
                   preset_label: str = "scene", label: str = "scene") -> dict[str, Any] | None:
    """The scene an episode runs on instead of the tree's ``written`` block: another ``preset`` (keeping what of
    the block that preset also declares), or a YAML file's scene (``preset`` ends in ``.yaml``: the file's
    ``scene:`` block, or the whole file when it has none, checked as a tree's block is), and scene parameters
    set (``(name, text)``, text read as YAML); None when neither is given. An unknown preset, parameter or a bad
    value is an InputError at the labels (or the file's lines)."""
    if not preset and not assignments:
        return None
    from handlebt.executive.simulation import (
        DEFAULT_PRESET,
        check_nested_assignments,
        check_preset,
        moved_scene,
        scene_file,
        scene_params,
    )

    if preset and preset.endswith((".yaml", ".yml")):
        scene = scene_file(preset)
    elif preset:
        check_preset(preset, preset_label)
        scene = moved_scene(dict(written), preset)
    else:
        scene = {"preset": written.get("preset", DEFAULT_PRESET), **written}
    values = check_assignments(assignments, scene_params(scene["preset"]), label, f"{scene['preset']} scene parameter")
    check_nested_assignments(scene["preset"], assignments, label)
    return {**scene, **values}


def _check_whole(value: object, label: str, lowest: int, below: int | None = None) -> int:
    if (isinstance(value, bool) or not isinstance(value, int) or value < lowest
            or (below is not None and value >= below)):
        rule = f"in [{lowest}, {below})" if below is not None else f"at least {lowest}"
        raise InputError.at(label, f"expected a whole number {rule}, got {value!r}", line=0)
    return value


def _check_positive(value: object, label: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0 < value < 1e6:
        raise InputError.at(label, f"expected a positive number, got {value!r}", line=0)
    return float(value)


def _split_scene_and_faults(given: Mapping[str, object], scene: str | Mapping[str, object] | None,
                            faults: Mapping[str, object] | None) -> tuple[str | None, dict[str, object],
                                                                          dict[str, object]]:
    """The preset, the scene parameters and the faults a call names (``scene=``, ``faults=`` and keywords: a
    keyword that is no fault is taken for a scene parameter)."""
    block: dict[str, object] = {"preset": scene} if isinstance(scene, str) else dict(scene or {})
    chosen = block.pop("preset", None)
    if chosen is not None and not isinstance(chosen, str):
        raise InputError.at("scene", f"expected a scene preset's name, got {chosen!r}", line=0)
    injected: dict[str, object] = dict(faults or {})
    for name, value in given.items():
        if name == "preset":
            raise InputError.at(name, "the preset is chosen with scene=PRESET", line=0)
        (injected if name in FAULTS_BY_NAME else block)[name] = value
    return chosen, block, injected


def _pairs(values: Mapping[str, object]) -> list[tuple[str, str]]:
    return [(name, as_written(value)) for name, value in values.items()]


def _declares_model(path: Path) -> bool:
    from handlebt.executive.core.yaml_source import load_yaml_file

    doc = load_yaml_file(path, str(path))
    declared = doc.value.get("parameters") if doc is not None and doc.is_map else None
    return declared is not None and declared.is_map and "model" in declared.value


def _loaded(tree: TreeSource | TreeSpec, given: Mapping[str, object] | None, learn: Path | None) -> TreeSpec:
    """The tree to run: loaded (or reloaded, when parameters are set on a loaded one) with the learner's model."""
    path = tree.path if isinstance(tree, TreeSpec) else tree_path(tree)
    parameters: dict[str, object] = dict(tree.overrides) if isinstance(tree, TreeSpec) else {}
    parameters.update(given or {})
    if learn is not None:
        if "model" in parameters:
            raise InputError.at("learn", "the learner sets the tree's `model` parameter; do not set it too",
                                line=0)
        if not _declares_model(path):
            raise InputError.at("learn", f"{path} has no `model` parameter for the learner to set; a tree learns "
                                         "when its sample_grasp takes `model: \"${model}\"` (as the shipped trees do)",
                                line=0)
        parameters["model"] = str(learn)
    if isinstance(tree, TreeSpec) and not given and learn is None:
        return tree
    return load_tree(path, parameters)


def _episode_settings(tree: TreeSource | TreeSpec, given: Mapping[str, object] | None,
                      scene: str | Mapping[str, object] | None, faults: Mapping[str, object] | None,
                      keywords: Mapping[str, object], learn: Path | None
                      ) -> tuple[TreeSpec, dict[str, Any] | None, dict[str, Any]]:
    """The tree (loaded with its parameters and the learner's model), the scene override and the faults that
    ``run`` and ``collect`` are given; InputError with every problem."""
    preset, scene_set, injected = _split_scene_and_faults(keywords, scene, faults)
    spec = _loaded(tree, given, learn)
    try:
        override = scene_override(spec.scene, preset, _pairs(scene_set))
    except InputError as exc:  # a keyword that is neither a fault nor one of the scene's parameters: say both
        unknown = [d for d in exc.diagnostics if d.message.startswith("unknown")
                   and d.location.file.removeprefix("scene ") in keywords]
        for problem in unknown:
            name = problem.location.file.removeprefix("scene ")
            exc.diagnostics[exc.diagnostics.index(problem)] = Diagnostic(
                Location(name, 0), f"neither a fault{suggestion(name, FAULTS_BY_NAME)} nor a parameter of the "
                                   f"{(preset or spec.scene.get('preset'))!r} scene; faults: "
                                   f"{', '.join(FAULTS_BY_NAME)} (`handlebt fields` lists both)")
        raise InputError(exc.diagnostics) from None
    return spec, override, {**spec.faults, **check_assignments(_pairs(injected), FAULTS_BY_NAME, "faults", "fault")}


def with_sensors(spec: TreeSpec, sensors: str | Mapping[str, object] | None) -> TreeSpec:
    """The tree with its ``sensors:`` block replaced: a profile's name (``"ideal"``, as ``--sensors ideal``) or a
    whole block; ``None`` keeps the tree's. InputError when it is wrong."""
    if sensors is None:
        return spec
    from handlebt.executive.simulation import sensor_params

    block: dict[str, object] = {"profile": sensors} if isinstance(sensors, str) else dict(sensors)
    return dataclasses.replace(spec, sensors=check_assignments(_pairs(block), sensor_params(), "sensors",
                                                               "sensor parameter"))


def _recording_path(record: str | os.PathLike[str] | bool | None, tree: TreeSpec, seed: int) -> Path | None:
    if record is None or record is False:
        return None
    path = default_recording(tree, seed) if record is True else Path(record)
    if path.is_dir():
        raise InputError.at("record", f"{path} is a folder; expected a file such as run.rrd", line=0)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
    except OSError as exc:
        raise InputError.at("record", f"cannot write {path}: {exc.strerror}", line=0) from None
    return path


def _world_factory(gui: bool, engine: str) -> WorldFactory:
    from handlebt.executive.simulation import check_engine, engine_world, simulated_world

    engine = check_engine(engine)
    if not gui:
        return engine_world(engine)
    if engine != "pybullet":
        raise InputError.at("gui", f"the window is PyBullet's; the {engine} engine runs headless", line=0)
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise InputError.at("gui", "no display (DISPLAY is not set); run without gui for headless mode", line=0)
    factory: Callable[[dict[str, Any], int], World] = functools.partial(simulated_world, gui=True)
    return factory


def _learner(stack: ExitStack, learn: Path, model: Path, tree: TreeSpec, seed: int) -> LifelongLearner:
    from handlebt.executive.learning.lifelong import LifelongLearner
    from handlebt.models.experience import ExperienceStore, StoreError

    try:
        store: ExperienceStore = stack.enter_context(ExperienceStore(learn))
    except StoreError as exc:
        raise InputError.at("learn", str(exc), line=0) from None
    learner = LifelongLearner(store, model, f"learn-{file_safe(tree.path.stem)}-{seed}-{uuid.uuid4().hex[:8]}")
    learner.start()
    return learner


def _learned(learner: LifelongLearner | None, result: EpisodeResult, tree: TreeSpec, index: int) -> Refit | None:
    """The learner's refit after an episode (None without one); a store it cannot write stops the run (InputError
    at ``learn``), the rows it holds kept."""
    if learner is None:
        return None
    from handlebt.models.experience import StoreError

    try:
        return learner.learn(result, tree, index)
    except StoreError as exc:
        raise InputError.at("learn", str(exc), line=0) from None


def _closed_by(stack: ExitStack, observer: Observer) -> Observer:
    stack.callback(observer.close)
    return observer


def _observers(stack: ExitStack, tree: TreeSpec, recording: Path | None, spawn: bool, groot: int | None,
               pace: float | None) -> tuple[Observer, ...]:
    """The run's observers, each closed by ``stack``: the recorder and its BT.CPP replay log, the Groot2
    publisher, the pacer (real time by default while Groot2 watches)."""
    observers: list[Observer] = []
    if recording is not None:
        from handlebt.executive.btcpp.btlog import BtLogWriter
        from handlebt.executive.observers.recorder import Recorder

        observers.append(_closed_by(stack, Recorder(recording, application=f"handlebt-{file_safe(tree.name)}",
                                                     spawn=spawn)))
        observers.append(_closed_by(stack, BtLogWriter(recording.with_suffix(".btlog"), tree)))
    if groot is not None:
        from handlebt.executive.btcpp.groot import GrootPublisher

        observers.append(_closed_by(stack, GrootPublisher(tree, groot)))
    pace = pace if pace is not None else 1.0 if groot is not None else None
    if pace is not None:
        from handlebt.executive.observers.pacer import Pacer

        observers.append(_closed_by(stack, Pacer(pace)))
    return tuple(observers)


def run(
    tree: TreeSource | TreeSpec,
    *,
    episodes: int = 1,
    seed: int = 0,
    set: Mapping[str, object] | None = None,
    scene: str | Mapping[str, object] | None = None,
    faults: Mapping[str, object] | None = None,
    sensors: str | Mapping[str, object] | None = None,
    record: str | os.PathLike[str] | bool | None = None,
    learn: str | os.PathLike[str] | None = None,
    groot: int | None = None,
    pace: float | None = None,
    max_sim_time: float | None = None,
    gui: bool = False,
    spawn: bool = False,
    on_episode: Callable[[EpisodeDone], None] | None = None,
    world: WorldFactory | None = None,
    engine: str = "pybullet",
    **scene_and_faults: object,
) -> RunReport:
    """Run ``episodes`` episodes of a tree on the simulated robot (seeds ``seed``, ``seed + 1``, ...).

    ``tree`` is a file, a shipped tree's name (``"open_drawer"``) or a tree from ``load_tree``; ``set``
    its parameters. The scene is the tree's ``scene:`` block unless ``scene`` names another preset (or is a
    mapping with ``preset`` and parameters); any other keyword is a fault (``detector_miss=0.3``, see
    ``handlebt fields faults``) or one of the scene's parameters (``swing="push"``, ``handlebt fields scenes``).
    ``sensors`` replaces the tree's ``sensors:`` block: ``"ideal"`` (exact senses, an ablation), ``"realistic"``
    (the default) or a block (``{"depth_noise": 2.0}``, see ``handlebt fields sensors``).
    ``record`` writes a rerun recording and its BT.CPP replay log (``True``: ``runs/TREE-SEED.rrd``);
    ``learn`` names an experience store to learn from after every episode (the model beside it);
    ``groot`` serves Groot2's live monitor on that port (paced to real time unless ``pace`` says otherwise).
    ``engine`` is the simulation's physics engine: ``"pybullet"`` (the default) or ``"mujoco"`` (the same scenes,
    robot and referee on MuJoCo; ``pip install 'handlebt[mujoco]'``).
    ``world`` runs the episodes on your own world instead of the simulation (a real robot's driver,
    another simulator): a callable ``(scene, seed) -> World`` (see ``World``;
    the skills act through its ``robot_interface()``). Returns a ``RunReport``; raises ``InputError`` on
    any bad input, before anything runs.
    """
    episodes = _check_whole(episodes, "episodes", 1)
    seed = _check_whole(seed, "seed", 0, MAX_SEED)
    if groot is not None:
        groot = _check_whole(groot, "groot", 1024, 65535)
    pace = None if pace is None else _check_positive(pace, "pace")
    limit = DEFAULT_MAX_SIM_TIME if max_sim_time is None else _check_positive(max_sim_time, "max_sim_time")
    if spawn and record in (None, False):
        raise InputError.at("spawn", "a live viewer streams the recording: give record= too", line=0)
    model = None
    if learn is not None:
        from handlebt.models.experience import model_beside

        model = model_beside(Path(learn)).resolve()
    spec, override, chosen_faults = _episode_settings(tree, set, scene, faults, scene_and_faults, model)
    if world is None:
        from handlebt.executive.simulation import check_scene_engine

        check_scene_engine(override or spec.scene, engine)
    spec = with_sensors(spec, sensors)
    world_factory = world if world is not None else _world_factory(gui, engine)
    recording = _recording_path(record, spec, seed)
    results: list[EpisodeResult] = []
    learner: LifelongLearner | None = None
    with ExitStack() as stack:  # every input is valid by now: what is opened from here on is closed whatever happens
        observers = _observers(stack, spec, recording, spawn and _can_spawn(), groot, pace)
        if learn is not None and model is not None:
            learner = _learner(stack, Path(learn), model, spec, seed)
        for index, result in enumerate(run_episodes(spec, seed, episodes, world_factory, scene_override=override,
                                                    max_sim_time=limit, observers=observers, faults=chosen_faults)):
            results.append(result)
            refit = _learned(learner, result, spec, index)
            if on_episode is not None:
                on_episode(EpisodeDone(index, episodes, result, learner is not None, refit))
    return RunReport(spec.name, results, recording, active(chosen_faults),
                     learner.to_json() if learner is not None else None,
                     _recording_parts(recording))


def _recording_parts(recording: Path | None) -> list[Path]:
    """The files of the run's recording (none when it did not record)."""
    if recording is None:
        return []
    from handlebt.executive.observers.recorder import recording_parts

    return recording_parts(recording)


@dataclass
class CollectReport(_Tally):
    """The result of ``collect``: the episodes (in the order they finished), the batch they were stored
    under, and how many rows the store holds now."""

    tree: str
    store: Path
    batch: str
    episodes: list[EpisodeResult]
    rows_before: int
    rows_after: int

    def summary(self) -> str:
        """One line for a person, as ``handlebt collect`` prints it."""
        return (f"{self.tree}: {self.succeeded}/{len(self.episodes)} episodes succeeded; wrote "
                f"{self.rows_after - self.rows_before} rows (batch {self.batch}) to {self.store}, which now holds "
                f"{self.rows_after}")


def collect(
    tree: TreeSource | TreeSpec,
    *,
    episodes: int,
    store: str | os.PathLike[str],
    seed: int = 0,
    workers: int = 1,
    set: Mapping[str, object] | None = None,
    scene: str | Mapping[str, object] | None = None,
    faults: Mapping[str, object] | None = None,
    sensors: str | Mapping[str, object] | None = None,
    max_sim_time: float | None = None,
    ray: str | None = None,
    progress: bool = True,
    engine: str = "pybullet",
    **scene_and_faults: object,
) -> CollectReport:
    """Run ``episodes`` episodes of a tree (seeds ``seed``, ...) on ``workers`` processes (or Ray tasks: ``ray``
    is ``"local"`` or a cluster's address) and append each to the experience store at ``store`` (created if
    new) as it finishes, for ``handlebt train``. The tree, scene, faults, sensors and engine are given as to
    ``run``; ``progress`` shows a progress line on stderr. Raises ``InputError`` on any bad input."""
    from handlebt.executive.simulation import check_engine

    engine = check_engine(engine)
    episodes = _check_whole(episodes, "episodes", 1)
    seed = _check_whole(seed, "seed", 0, MAX_SEED)
    workers = _check_whole(workers, "workers", 1)
    limit = DEFAULT_MAX_SIM_TIME if max_sim_time is None else _check_positive(max_sim_time, "max_sim_time")
    spec, override, chosen_faults = _episode_settings(tree, set, scene, faults, scene_and_faults, None)
    from handlebt.executive.simulation import check_scene_engine

    check_scene_engine(override or spec.scene, engine)
    spec = with_sensors(spec, sensors)
    from handlebt.executive.core.runner import episode_seeds
    from handlebt.executive.learning.collect import collect as collect_episodes
    from handlebt.models.experience import ExperienceStore, StoreError

    try:
        opened = ExperienceStore(Path(store))
    except StoreError as exc:
        raise InputError.at("store", str(exc), line=0) from None
    with opened:
        before = opened.count()
        try:
            batch, results = collect_episodes(spec, episode_seeds(seed, episodes), opened, workers, override, limit,
                                              progress=progress, faults=chosen_faults, ray_address=ray,
                                              engine=engine)
        except StoreError as exc:  # another process holds the store, or its disk is full: stop, keep what is in it
            raise InputError.at("store", str(exc), line=0) from None
        after = opened.count()
    return CollectReport(spec.name, Path(store), batch, results, before, after)


def _can_spawn() -> bool:
    """Whether a live viewer can start here; says why not on stderr (the file is recorded either way)."""
    import shutil

    if shutil.which("rerun") is None:
        print("handlebt: no rerun viewer on PATH (pip install rerun-sdk); recording to the file only",
              file=sys.stderr)
        return False
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        print("handlebt: no display for a live viewer (DISPLAY is not set); recording to the file only",
              file=sys.stderr)
        return False
    return True
