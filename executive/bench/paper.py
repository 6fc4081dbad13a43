"""``handlebt bench paper``: the reference paper's experiment, reproduced on the simulator.

For the drawer and the fridge: rollouts sampling uniformly in the inflated perceived handle box with
the robot at its training pose (straight in front), a W-MLE fit, then rollouts sampling the fitted
Gaussian with the robot's start pose randomised. Besides the paper's 5/3/1 weighting it scores the
variants we ship: success-only weights, refitted for further rounds on fresh rollouts, and the last
model sampled at half its spread, as the shipped trees use it. Every
evaluation uses the same seeds, so the rows compare like with like.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.core.tree_loader import TreeSpec, load_tree
from executive.learning.collect import collect
from executive.shipped import SHIPPED_TREES
from models import grasp_model
from models.experience import ExperienceStore
from models.grasp_model import WEIGHTINGS
from models.task import GraspAttempt, Outcome

TREE = SHIPPED_TREES / "grasp_and_pull.yaml"
HANDLES = {"drawer": "horizontal_bar", "fridge": "vertical_bar"}
# The paper's Table I: successful grasp, successful pull, total success, of 50 rollouts.
PAPER = {("drawer", "uniform"): (14, 7, 14), ("drawer", "gaussian"): (30, 11, 30),
         ("fridge", "uniform"): (13, 6, 13), ("fridge", "gaussian"): (20, 7, 20)}
TRAINING_POSE = {"start_dx": 0.0, "start_dy": 0.0, "start_yaw": 0.0}
ROUNDS = 3  # success-only fits: the first on the uniform rollouts, then two of half as many rollouts each
EXPLOIT_SPREAD = 0.5  # how the shipped trees sample a learned model: half its standard deviations


@dataclass
class Row:
    handle: str
    sampling: str
    grasps: int
    pulls: int
    episodes: int
    training_rollouts: int
    from_model: int = 0  # episodes whose grasp was drawn from a fitted model (the rest: uniform)
    positions: list[list[float]] = field(default_factory=list, repr=False)
    outcomes: list[str] = field(default_factory=list, repr=False)

    @property
    def success_rate(self) -> float:
        return self.pulls / self.episodes if self.episodes else 0.0

    def to_json(self) -> dict[str, Any]:
        return {"handle": self.handle, "sampling": self.sampling, "grasps": self.grasps, "pulls": self.pulls,
                "episodes": self.episodes, "success_rate": round(self.success_rate, 4),
                "training_rollouts": self.training_rollouts, "from_model": self.from_model}


def _row(handle: str, sampling: str, results: list[Any], training_rollouts: int) -> Row:
    ordered = sorted(results, key=lambda r: r.seed)
    attempts = [r.report.grasps[0] for r in ordered if r.report.grasps]
    outcomes = [r.report.outcome for r in ordered]
    return Row(handle, sampling, sum(o.level >= Outcome.GRASP.level for o in outcomes),
               outcomes.count(Outcome.GRASP_PULL), len(ordered), training_rollouts,
               sum(a.source == "gaussian" for a in attempts),
               [a.position for a in attempts], [str(a.outcome) for a in attempts])


def _tree(model: Path | None, spread: float = 1.0) -> TreeSpec:
    overrides = {"model": str(model) if model else "null", "min_samples": "1", "spread": str(spread)}
    return load_tree(TREE, overrides=overrides)


def _fit_and_save(handle_class: str, attempts: list[GraspAttempt], weighting: str, rounds: int,
                  path: Path) -> Path | None:
    """Fit and save a model; None when no attempt has a positive weight (the rollouts then sample uniformly)."""
    try:
        model = grasp_model.fit(handle_class, attempts, WEIGHTINGS[weighting], rounds=rounds)
    except ValueError:
        return None
    grasp_model.save(model, path)
    return path


def bench_paper(episodes: int = 50, seed: int = 0, workers: int = 2, out: Path = Path("runs/bench-paper"),
                progress: bool = True) -> dict[str, Any]:
    """Run the protocol for both handles; return the rows and where the figures and models were written."""
    out.mkdir(parents=True, exist_ok=True)
    store_path = out / f"experience-{seed}.sqlite"
    for stale in out.glob(f"experience-{seed}.sqlite*"):
        stale.unlink()
    rows: list[Row] = []
    train_seeds = [seed + i for i in range(episodes)]
    round_size = max(1, episodes // 2)
    eval_seeds = [seed + 100_000 + i for i in range(episodes)]
    with ExperienceStore(store_path) as store:
        for handle, handle_class in HANDLES.items():
            training = {"preset": handle, **TRAINING_POSE}
            randomised = {"preset": handle}

            def run(tree: TreeSpec, seeds: list[int], scene: dict[str, Any], label: str,
                    handle: str = handle) -> tuple[str, list[Any]]:
                return collect(tree, seeds, store, workers, scene_override=scene, batch=f"{handle}-{label}-{seed}",
                               progress=progress)

            batch, results = run(_tree(None), train_seeds, training, "uniform")
            rows.append(_row(handle, "uniform", results, 0))
            attempts = store.attempts(handle_class, batch)
            current: Path | None = None
            for name, weighting in (("gaussian", "paper"), ("gaussian, success only", "success_only")):
                current = _fit_and_save(handle_class, attempts, weighting, 1, out / f"{handle}-{weighting}.yaml")
                _, results = run(_tree(current), eval_seeds, randomised, weighting)
                rows.append(_row(handle, name, results, episodes))
            # further rounds: sample the current success-only model at the training pose, refit on that batch
            for round_number in range(2, ROUNDS + 1):
                seeds = [seed + 50_000 * round_number + i for i in range(round_size)]
                batch, _ = run(_tree(current), seeds, training, f"round{round_number}")
                refined = [a for a in store.attempts(handle_class, batch) if a.source == "gaussian"]
                path = out / f"{handle}-success_only-{round_number}rounds.yaml"
                current = _fit_and_save(handle_class, refined, "success_only", round_number, path) or current
                _, results = run(_tree(current), eval_seeds, randomised, f"{round_number}rounds")
                rows.append(_row(handle, f"gaussian, success only, {round_number} rounds", results,
                                 episodes + (round_number - 1) * round_size))
            # the same model used rather than explored: sampled at half its fitted spread
            _, results = run(_tree(current, EXPLOIT_SPREAD), eval_seeds, randomised, "exploit")
            rows.append(_row(handle, f"gaussian, success only, {ROUNDS} rounds, half spread", results,
                             rows[-1].training_rollouts))
    figures = _figures(rows, out)
    return {"rows": rows, "figures": figures, "store": str(store_path), "models": sorted(map(str, out.glob("*.yaml")))}


def format_table(rows: list[Row]) -> str:
    """The paper's table with our rows, and the paper's own numbers beside them."""
    head = (f"{'handle':7} {'sampling':46} {'grasp':>6} {'pull':>5} {'total':>6} {'%':>5}   "
            f"{'paper: grasp':>12} {'pull':>5} {'total':>6} {'%':>5}")
    lines = [head, "-" * len(head)]
    for row in rows:
        paper = PAPER.get((row.handle, row.sampling))
        theirs = (f"{paper[0]:>12} {paper[1]:>5} {paper[2]:>6} {paper[2] / 50:>5.0%}" if paper else "")
        lines.append(f"{row.handle:7} {row.sampling:46} {row.grasps:>6} {row.pulls:>5} {row.pulls:>6} "
                     f"{row.success_rate:>5.0%}   {theirs}")
    lines.append("grasp: both fingers held the handle; pull: it also opened (drawer 0.25 m, door 60 deg); total: "
                 "opened. The paper counted a held grasp as total success.")
    return "\n".join(lines)


def _figures(rows: list[Row], out: Path) -> list[str]:
    """The learning curve and, per handle, a Fig. 5-style scatter of the training grasps (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    fig, ax = plt.subplots(figsize=(6, 4))
    for handle in HANDLES:
        mine = [r for r in rows if r.handle == handle]
        line = [r for r in mine if r.sampling == "uniform" or r.sampling.startswith("gaussian, success only")]
        ax.plot([r.training_rollouts for r in line], [100 * r.success_rate for r in line], "o-",
                label=f"{handle}: success-only W-MLE")
        paper_fit = [r for r in mine if r.sampling == "gaussian"]
        ax.plot([r.training_rollouts for r in paper_fit], [100 * r.success_rate for r in paper_fit], "s",
                label=f"{handle}: 5/3/1 W-MLE (paper)")
    ax.set(xlabel="training rollouts", ylabel="success (%) over evaluation rollouts", ylim=(0, 105),
           title="Learning where to grasp")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "learning_curve.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(str(path))
    for handle in HANDLES:
        uniform = next(r for r in rows if r.handle == handle and r.sampling == "uniform")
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
        fig.suptitle(f"{handle}: uniform training grasps (handle frame) by outcome")
        fig.tight_layout()
        path = out / f"grasps_{handle}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(str(path))
    return written
