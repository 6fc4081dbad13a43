"""``handlebt bench paper``: the reference paper's experiment and the baselines beside it, on seed splits.

For each handle (the drawer's horizontal bar, the fridge's vertical bar, the knob cabinet's knob, the
lever door's lever; ``handles`` chooses some) every method trains on the
same training scenes (``2 × episodes`` rollouts, the robot at its training pose) and is scored on
the same ``episodes`` scenes of the evaluation split (validation or test; start pose randomised),
looking with the CNN detector as the trees do:

- **uniform**: no training, grasps drawn uniformly in the inflated perceived handle box;
- **W-MLE 5/3/1** (the paper's Algorithm 1): one fit on the first half of the uniform rollouts (the
  paper's protocol), and one on all of them (the same budget as the others);
- **success-only W-MLE, refitted**: a fit on the first half of the uniform rollouts, then rounds of a
  quarter each that sample the last model, each refitted on its own round; scored as fitted and at
  half its spread, as the shipped trees sample it (``--ship`` writes these models);
- **cross-entropy method**: a quarter uniform, then rounds of a quarter sampling the last Gaussian,
  refitted on each round's elite fraction with smoothing;
- **lifelong**: the rollouts one after the other, refitted after each from the robot's own verdicts
  (``lifelong``), sampled at half spread as the shipped trees do;
- an ablation: the shipped model with the oracle detector.

Training seeds come from the training split, evaluation seeds from the chosen split, each
replicate from its own block (``handlebt.executive.learning.splits``): no scene is shared. Every model file
written says where it came from (``provenance``).
"""

from __future__ import annotations

import json
import multiprocessing
from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import TreeSpec, load_tree
from handlebt.executive.learning.collect import Batch, collect_batches, start_worker
from handlebt.executive.learning.lifelong import LifelongLearner
from handlebt.executive.learning.provenance import provenance
from handlebt.executive.learning.splits import Split, seeds
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.executive.simulation import DEFAULT_ENGINE, engine_world
from handlebt.models import grasp_model
from handlebt.models.experience import ExperienceStore
from handlebt.models.grasp_model import WEIGHTINGS, GraspModel
from handlebt.models.task import GraspAttempt, Outcome

TREE = SHIPPED_TREES / "grasp_and_pull.yaml"
HANDLES = {"drawer": "horizontal_bar", "fridge": "vertical_bar", "knob_cabinet": "knob", "lever_door": "lever"}
"""Each scene bench paper learns on, and the class of the handle it opens."""
# The paper's Table I: successful grasp, successful pull, total success, of 50 rollouts.
PAPER = {("drawer", "uniform"): (14, 7, 14), ("drawer", "wmle-5-3-1-paper"): (30, 11, 30),
         ("fridge", "uniform"): (13, 6, 13), ("fridge", "wmle-5-3-1-paper"): (20, 7, 20)}
TRAINING_POSE = {"start_dx": 0.0, "start_dy": 0.0, "start_yaw": 0.0}
ROUNDS = 3  # success-only fits: the first on half the uniform rollouts, then two rounds of a quarter each
EXPLOIT_SPREAD = 0.5  # how the shipped trees sample a learned model: half its standard deviations
CEM_ELITE, CEM_SMOOTHING = 0.2, 0.7
DETECTOR = "cnn"
WINDOW_PARTS = 4  # the learning curve: training success in quarters of the budget


@dataclass
class Row:
    """One method scored on the evaluation scenes."""

    handle: str
    method: str
    sampling: str
    split: str
    detector: str
    grasps: int
    pulls: int
    episodes: int
    training_rollouts: int
    from_model: int = 0  # episodes whose grasp was drawn from a fitted model (the rest: uniform)
    model: str | None = None
    positions: list[list[float]] = field(default_factory=list, repr=False)
    outcomes: list[str] = field(default_factory=list, repr=False)

    @property
    def success_rate(self) -> float:
        return self.pulls / self.episodes if self.episodes else 0.0

    def to_json(self) -> dict[str, Any]:
        return {"handle": self.handle, "method": self.method, "sampling": self.sampling, "split": self.split,
                "detector": self.detector, "grasps": self.grasps, "pulls": self.pulls, "episodes": self.episodes,
                "success_rate": round(self.success_rate, 4), "training_rollouts": self.training_rollouts,
                "from_model": self.from_model, "model": self.model}


@dataclass
class Curve:
    """How often a method's own training rollouts opened the handle, quarter by quarter of its budget."""

    handle: str
    method: str
    rollouts: list[int]
    success: list[float]

    def to_json(self) -> dict[str, Any]:
        return {"handle": self.handle, "method": self.method, "rollouts": self.rollouts,
                "success": [round(s, 4) for s in self.success]}


def _opened(results: list[Any]) -> list[bool]:
    return [r.report.outcome == Outcome.GRASP_PULL for r in sorted(results, key=lambda r: r.seed)]


METHODS = ("uniform", "wmle-5-3-1-paper", "wmle-5-3-1", "success-only", "success-only-half-spread",
           "success-only-half-spread-oracle", "cem", "lifelong")  # the order of the rows, and of the curves
Method = Generator[list[Batch], list[list[Any]], None]
"""A method as it runs beside the others: it yields the batches it needs next and is sent their results."""


class _HandleBench:
    """The methods on one handle: training on the training split, scoring on the evaluation split.

    The methods run side by side (``side_by_side``): each pass of the workers runs every method's
    next batches together, so that no worker waits at the end of one method's batch for another's."""

    def __init__(self, handle: str, store: ExperienceStore, out: Path, episodes: int, replicate: int,
                 split: Split, workers: int, progress: bool, engine: str = DEFAULT_ENGINE):
        self.handle, self.handle_class = handle, HANDLES[handle]
        self.store, self.out, self.episodes, self.replicate = store, out, episodes, replicate
        self.split, self.workers, self.progress, self.engine = split, workers, progress, engine
        self.quarter = max(1, episodes // 2)
        self.budget = 2 * episodes
        self.evaluation = seeds(split, episodes, replicate)
        self.rows: list[Row] = []
        self.curves: list[Curve] = []
        self.shipped: dict[str, Any] = {}
        from handlebt.models.detector import loaded_files  # torch: only once a bench runs

        # the files the training rollouts looked with, hashed once for every model this handle's methods save
        self.detector_files = loaded_files() if DETECTOR == "cnn" else None

    def training_seeds(self, offset: int, count: int) -> list[int]:
        return seeds(Split.TRAINING, count, self.replicate, offset)

    def tree(self, model: Path | None, spread: float = 1.0, detector: str = DETECTOR) -> TreeSpec:
        overrides = {"model": str(model.resolve()) if model else "null", "min_samples": "1", "spread": str(spread),
                     "detector": detector}
        return load_tree(TREE, overrides=overrides)

    def batch(self, tree: TreeSpec, episode_seeds: list[int], label: str, training: bool) -> Batch:
        scene = {"preset": self.handle, **(TRAINING_POSE if training else {})}
        return Batch(tree, episode_seeds, f"{self.handle}-{label}-{self.split}-{self.replicate}", scene)

    def side_by_side(self, methods: list[Method], late: Method | None = None,
                     late_ready: Callable[[], bool] = lambda: False) -> None:
        """Run ``methods`` to their ends, each pass of the workers running every method's next batches;
        ``late`` joins once ``late_ready()`` (or when nothing else is left to run)."""
        waiting = [(m, batches) for m in methods if (batches := _advance(m, None)) is not None]
        while waiting or late is not None:
            if late is not None and (late_ready() or not waiting):
                if (batches := _advance(late, None)) is not None:
                    waiting.append((late, batches))
                late = None
            if not waiting:
                continue
            done = collect_batches([b for _, batches in waiting for b in batches], self.store, self.workers,
                                   progress=self.progress, engine=self.engine)
            waiting = [(m, after) for m, batches in waiting
                       if (after := _advance(m, [done[b.name] for b in batches])) is not None]
        self.rows.sort(key=lambda row: METHODS.index(row.method))
        self.curves.sort(key=lambda curve: METHODS.index(curve.method))

    def score(self, method: str, sampling: str, model: Path | None, training_rollouts: int, spread: float = 1.0,
              detector: str = DETECTOR) -> Method:
        """Score a method on the evaluation scenes: a step of a method (``yield from`` it)."""
        (results,) = yield [self.batch(self.tree(model, spread, detector), self.evaluation, f"eval-{method}", False)]
        ordered = sorted(results, key=lambda r: r.seed)
        attempts = [r.report.grasps[0] for r in ordered if r.report.grasps]
        outcomes = [r.report.outcome for r in ordered]
        self.rows.append(Row(self.handle, method, sampling, str(self.split), detector,
                             sum(o.level >= Outcome.GRASP.level for o in outcomes),
                             outcomes.count(Outcome.GRASP_PULL), len(ordered), training_rollouts,
                             sum(a.source == "gaussian" for a in attempts), str(model) if model else None,
                             [a.position for a in attempts], [str(a.outcome) for a in attempts]))

    def scores(self, *methods: Method) -> Method:
        """Several ``score`` steps in one pass."""
        wanted = [next(m) for m in methods]
        results = yield [b for batches in wanted for b in batches]
        for m in methods:
            _advance(m, [results.pop(0)])

    def save(self, model: GraspModel, name: str, batches: list[str], rollouts: int, **facts: Any) -> Path:
        first, last = self.training_seeds(0, 1)[0], self.training_seeds(0, self.budget)[-1]
        model.provenance = provenance(replicate=self.replicate, training_seeds=[first, last],
                                      store=str(self.store.path), batches=batches, detector=DETECTOR,
                                      detector_files=self.detector_files,
                                      rollouts=rollouts, rounds=model.rounds, **facts)
        path = self.out / f"{self.handle}-{name}.yaml"
        grasp_model.save(model, path)
        return path

    def curve(self, method: str, opened: list[bool]) -> None:
        size = max(1, len(opened) // WINDOW_PARTS)
        windows = [opened[i:i + size] for i in range(0, len(opened), size)]
        self.curves.append(Curve(self.handle, method, [min(len(opened), (i + 1) * size) for i in range(len(windows))],
                                 [sum(w) / len(w) for w in windows]))

    # -- the methods -------------------------------------------------------------------------------

    def all_methods(self, lifelong_pool: Any | None) -> dict[str, Any]:
        """Run every method; return the rollouts the shipped (success-only) model was last fitted on.

        With a pool (one process), the lifelong robot, whose rollouts must run one after another, trains
        there beside the other methods' batches (it would otherwise leave a core idle)."""
        job = (self.handle, self.replicate, self.out, self.training_seeds(0, self.budget), self.engine)
        if lifelong_pool is None:
            trained, ready = (lambda: _lifelong_training(*job)), (lambda: False)
        else:
            pending = lifelong_pool.apply_async(_lifelong_training, job)
            trained, ready = pending.get, pending.ready
        uniform_batch = self.batch(self.tree(None), self.training_seeds(0, self.budget), "uniform", True)
        rollouts: list[Any] = []
        # uniform sampling needs no training: it is scored beside the rollouts the others learn from
        self.side_by_side([self.rollouts(uniform_batch, rollouts), self.score("uniform", "uniform", None, 0)])
        uniform = sorted(rollouts, key=lambda r: r.seed)
        self.curve("uniform", _opened(uniform))
        half = self.budget // 2
        self.side_by_side([self.paper_methods(uniform, uniform_batch.name),
                           self.success_only(uniform[:half], uniform_batch.name),
                           self.cross_entropy(uniform[:self.quarter], uniform_batch.name)],
                          self.lifelong(trained), ready)
        return self.shipped

    def rollouts(self, batch: Batch, into: list[Any]) -> Method:
        """One batch's episodes, put ``into`` a list: a step with nothing to fit."""
        (results,) = yield [batch]
        into.extend(results)

    def paper_methods(self, uniform: list[Any], uniform_batch: str) -> Method:
        """The paper's W-MLE 5/3/1 fitted once on the uniform rollouts."""
        half = self.budget // 2
        first_half = [a for r in uniform[:half] for a in r.report.grasps]
        every = [a for r in uniform for a in r.report.grasps]
        steps = []
        for name, attempts, count in (("wmle-5-3-1-paper", first_half, half), ("wmle-5-3-1", every, self.budget)):
            path = self.fit_and_save(lambda attempts=attempts: grasp_model.fit(self.handle_class, attempts,
                                                                               WEIGHTINGS["paper"]),
                                     name, [uniform_batch], count, weighting="5,3,1", method=name)
            steps.append(self.score(name, f"W-MLE 5/3/1 on {count} uniform rollouts", path, count))
        yield from self.scores(*steps)

    def success_only(self, uniform: list[Any], uniform_batch: str) -> Method:
        first_half = [a for r in uniform for a in r.report.grasps]
        offset = len(uniform)
        batches, opened, fitted_on = [uniform_batch], _opened(uniform), first_half
        path = self.fit_and_save(lambda: grasp_model.fit(self.handle_class, first_half, WEIGHTINGS["success_only"]),
                                 "success_only-1rounds", batches, offset, weighting="success_only",
                                 method="success-only")
        for round_number in range(2, ROUNDS + 1):
            batch = self.batch(self.tree(path), self.training_seeds(offset, self.quarter),
                               f"success-only-round{round_number}", True)
            (results,) = yield [batch]
            offset += self.quarter
            batches.append(batch.name)
            opened += _opened(results)
            attempts = self.store.attempts(self.handle_class, batch.name)
            refined = [a for a in attempts if a.source == "gaussian"] if path is not None else attempts
            refit = self.fit_and_save(
                lambda refined=refined, round_number=round_number: grasp_model.fit(
                    self.handle_class, refined, WEIGHTINGS["success_only"], rounds=round_number),
                f"success_only-{round_number}rounds", list(batches), offset, weighting="success_only",
                method="success-only")
            if refit is not None:  # else nothing opened this round: keep the last model
                path, fitted_on = refit, refined
        self.curve("success-only", opened)
        yield from self.scores(
            self.score("success-only", f"success-only W-MLE, {ROUNDS} rounds", path, offset),
            self.score("success-only-half-spread", f"success-only W-MLE, {ROUNDS} rounds, half spread", path,
                       offset, EXPLOIT_SPREAD),
            self.score("success-only-half-spread-oracle", "the same, oracle detector (ablation)", path, offset,
                       EXPLOIT_SPREAD, "oracle"))
        self.shipped = {"model": path, "attempts": fitted_on}

    def fit_and_save(self, fit: Any, name: str, batches: list[str], rollouts: int, **facts: Any) -> Path | None:
        """Fit and save; None when the rollouts cannot make a model (nothing with a positive weight), and
        whoever would have sampled it samples uniformly instead."""
        try:
            model = fit()
        except ValueError:
            return None
        return self.save(model, name, batches, rollouts, **facts)

    def cross_entropy(self, first: list[Any], uniform_batch: str) -> Method:
        attempts = [a for r in first for a in r.report.grasps]
        batches, opened, offset = [uniform_batch], _opened(first), len(first)
        facts = {"method": "cem", "elite_fraction": CEM_ELITE, "smoothing": CEM_SMOOTHING}
        model = None
        try:
            model = grasp_model.cem_fit(self.handle_class, attempts, CEM_ELITE)
            path = self.save(model, "cem-1", batches, offset, **facts)
        except ValueError:  # no attempt at all (nothing detected): the next round samples uniformly
            path = None
        while offset < self.budget:
            count = min(self.quarter, self.budget - offset)
            batch = self.batch(self.tree(path), self.training_seeds(offset, count), f"cem-{offset}", True)
            (results,) = yield [batch]
            offset += count
            batches.append(batch.name)
            opened += _opened(results)
            try:
                model = grasp_model.cem_fit(self.handle_class, self.store.attempts(self.handle_class, batch.name),
                                            CEM_ELITE, model, CEM_SMOOTHING)
            except ValueError:
                continue
            path = self.save(model, f"cem-{model.rounds}", list(batches), offset, **facts)
        self.curve("cem", opened)
        yield from self.score("cem", f"cross-entropy method (elite {CEM_ELITE:.0%}, smoothing {CEM_SMOOTHING})",
                              path, offset)

    def lifelong(self, trained: Callable[[], tuple[list[bool], Path | None, float | None]]) -> Method:
        """The lifelong robot's training curve and its final model's test score (see ``_lifelong_training``)."""
        opened, model, label_accuracy = trained()
        self.curve("lifelong", opened)
        right = f" ({label_accuracy:.0%} right)" if label_accuracy is not None else ""
        yield from self.score("lifelong", f"lifelong: refit per rollout, robot's verdicts{right}", model, self.budget,
                              EXPLOIT_SPREAD)


def _advance(method: Method, results: list[list[Any]] | None) -> list[Batch] | None:
    """A method's next batches, once sent the results of its last (None: it has finished)."""
    try:
        return method.send(results)  # type: ignore[arg-type]
    except StopIteration:
        return None


def _lifelong_training(handle: str, replicate: int, out: Path, training_seeds: list[int],
                       engine: str = DEFAULT_ENGINE) -> tuple[list[bool], Path | None, float | None]:
    """The robot learning on its own: one rollout after another, refitted after each from its verdicts.
    Which rollouts opened the handle, the last model (None before any refit), how often its verdicts were right."""
    store_path = out / f"lifelong-{handle}-{replicate}.sqlite"
    for stale in out.glob(store_path.name + "*"):
        stale.unlink()
    with ExperienceStore(store_path) as store:
        learner = LifelongLearner(store, (out / f"{handle}-lifelong.yaml").resolve(), f"{handle}-lifelong-{replicate}")
        learner.start()
        tree = load_tree(TREE, overrides={**learner.overrides, "detector": DETECTOR, "spread": str(EXPLOIT_SPREAD)})
        opened = []
        for index, episode_seed in enumerate(training_seeds):
            result = run_episode(tree, episode_seed, engine_world(engine),
                                 scene_override={"preset": handle, **TRAINING_POSE})
            learner.learn(result, tree, index)
            opened.append(result.report.outcome == Outcome.GRASP_PULL)  # type: ignore[union-attr]
    return opened, learner.model_path if learner.refits else None, learner.label_accuracy


def bench_paper(episodes: int = 50, replicate: int = 0, split: Split = Split.TEST, workers: int = 2,
                out: Path = Path("runs/bench-paper"), progress: bool = True,
                ship: Path | None = None, handles: tuple[str, ...] = tuple(HANDLES),
                engine: str = DEFAULT_ENGINE) -> dict[str, Any]:
    """Run every method on each of ``handles`` (scenes of ``HANDLES``), on ``engine``; return the rows, curves,
    and where figures and models were written.

    ``ship``: a folder (``models/params``) to write the shipped models to, each with the rollouts it was
    fitted on (``<class>.rollouts.json``) so that refitting them reproduces it.
    """
    unknown = [h for h in handles if h not in HANDLES]
    if unknown:
        raise ValueError(f"no bench for {', '.join(unknown)}; expected some of {', '.join(HANDLES)}")
    out.mkdir(parents=True, exist_ok=True)
    some = "" if tuple(handles) == tuple(HANDLES) else "-" + "-".join(handles)
    store_path = out / f"experience-{split}-{replicate}{some}.sqlite"
    for stale in out.glob(store_path.name + "*"):
        stale.unlink()
    rows: list[Row] = []
    curves: list[Curve] = []
    shipped: list[str] = []
    # the lifelong robot's own process, for every handle (starting one costs seconds)
    lifelong = multiprocessing.get_context("spawn").Pool(1, initializer=start_worker) if workers > 1 else None
    try:
        with ExperienceStore(store_path) as store:
            for handle in handles:
                bench = _HandleBench(handle, store, out, episodes, replicate, split, workers, progress, engine)
                final = bench.all_methods(lifelong)
                rows += bench.rows
                curves += bench.curves
                if ship is not None:
                    shipped += ship_model(final["model"], final["attempts"], ship)
    finally:
        if lifelong is not None:
            lifelong.terminate()
            lifelong.join()
    figures = _figures(rows, curves, out)
    return {"rows": rows, "curves": curves, "figures": figures, "store": str(store_path),
            "models": sorted(map(str, out.glob("*.yaml"))), "shipped": shipped}


def ship_model(model_path: Path, attempts: list[GraspAttempt], folder: Path) -> list[str]:
    """Copy a fitted model to ``folder`` under its class's name, with the rollouts it was fitted on."""
    from handlebt.behaviours.model_files import load_grasp_model

    model = load_grasp_model(model_path)
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"{model.handle_class}.yaml"
    grasp_model.save(model, target)
    rollouts = folder / f"{model.handle_class}.rollouts.json"
    rollouts.write_text(json.dumps({"handle_class": model.handle_class, "weights": model.weights,
                                    "rounds": model.rounds, "floor": model.floor,
                                    "attempts": [a.to_json() for a in attempts]}, indent=1) + "\n")
    return [str(target), str(rollouts)]


def refit_shipped(rollouts: Path) -> GraspModel:
    """The model a shipped rollouts file refits to (what ``--ship`` wrote beside it must equal this)."""
    data = json.loads(rollouts.read_text())
    attempts = [GraspAttempt.from_json(a) for a in data["attempts"]]
    return grasp_model.fit(data["handle_class"], attempts, data["weights"], data["floor"], data["rounds"])


def format_table(rows: list[Row]) -> str:
    """Every method's row, and the paper's own numbers beside its two."""
    head = (f"{'handle':12} {'method':58} {'rollouts':>8} {'grasp':>6} {'pull':>5} {'%':>5}   "
            f"{'paper: grasp':>12} {'pull':>5} {'%':>5}")
    lines = [head, "-" * len(head)]
    for row in rows:
        paper = PAPER.get((row.handle, row.method))
        theirs = f"{paper[0]:>12} {paper[1]:>5} {paper[2] / 50:>5.0%}" if paper else ""
        lines.append(f"{row.handle:12} {row.sampling[:58]:58} {row.training_rollouts:>8} {row.grasps:>6} "
                     f"{row.pulls:>5} {row.success_rate:>5.0%}   {theirs}")
    split = rows[0].split if rows else "?"
    lines.append(f"scored on {rows[0].episodes if rows else 0} {split} scenes per row (start pose randomised); grasp: "
                 "both fingers held the handle; pull (= success): it also opened (drawer 0.25 m, door 60 deg). The "
                 "paper counted a held grasp as total success.")
    return "\n".join(lines)


def _figures(rows: list[Row], curves: list[Curve], out: Path) -> list[str]:
    """The learning curves (training success by rollouts, and each method's score) and Fig. 5-style scatters."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    handles = list(dict.fromkeys(row.handle for row in rows))
    fig, axes = plt.subplots(1, len(handles), figsize=(5.5 * len(handles), 4), sharey=True, squeeze=False)
    axes = axes[0]
    for axis, handle in zip(axes, handles, strict=True):
        for curve in (c for c in curves if c.handle == handle):
            (line,) = axis.plot(curve.rollouts, [100 * s for s in curve.success], "o-",
                                label=f"{curve.method} (training)")
            scored = next((r for r in rows if r.handle == handle and r.method == curve.method), None)
            if scored is not None:
                axis.plot([scored.training_rollouts], [100 * scored.success_rate], "*", markersize=12,
                          color=line.get_color())
        for row in rows:
            if row.handle == handle and row.method.startswith("wmle"):
                axis.plot([row.training_rollouts], [100 * row.success_rate], "s", label=f"{row.method} (scored)")
        axis.set(xlabel="training rollouts", title=f"{handle}: success against rollouts", ylim=(0, 105))
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7)
    axes[0].set_ylabel("opened (%)")
    fig.suptitle("lines: each method's own training rollouts, a quarter of its budget at a time; "
                 "★ and ■: scored on the evaluation scenes", fontsize=9)
    fig.tight_layout()
    path = out / "learning_curve.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(str(path))
    for handle in handles:
        uniform = next(r for r in rows if r.handle == handle and r.method == "uniform")
        fig, axes = plt.subplots(1, 2, figsize=(8, 3.6))
        for axis, (i, j, xlabel, ylabel) in zip(axes, ((1, 0, "y along the bar (cm)", "x out of the panel (cm)"),
                                                       (2, 0, "z across the bar (cm)", "x out of the panel (cm)")),
                                                strict=True):
            for wanted, colour in ((Outcome.FAIL, "red"), (Outcome.GRASP, "orange"), (Outcome.GRASP_PULL, "green")):
                points = [p for p, o in zip(uniform.positions, uniform.outcomes, strict=True) if o == wanted]
                if points:
                    axis.scatter([100 * p[i] for p in points], [100 * p[j] for p in points], s=14, c=colour,
                                 label=wanted)
            axis.set(xlabel=xlabel, ylabel=ylabel)
            axis.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"{handle}: uniform grasps (handle frame) by outcome")
        fig.tight_layout()
        path = out / f"grasps_{handle}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(str(path))
    return written
