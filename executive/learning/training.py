"""Fitting grasp models from the experience store, once or in rounds (``handlebt train``).

Use ``train``: the first round fits the W-MLE Gaussian to every attempt the store holds for a
handle class; each further round collects a batch of episodes that sample the current model (the
training tree must take the model as its ``model`` parameter) and refits on that batch alone, the
paper's step 5 done the cross-entropy way.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.tree_loader import TreeSpec
from handlebt.executive.learning.collect import collect
from handlebt.executive.learning.provenance import describe, provenance
from handlebt.executive.learning.splits import RANGES, Split, split_of
from handlebt.models import grasp_model
from handlebt.models.grasp_model import GraspModel

TreeLoader = Callable[[dict[str, str]], TreeSpec]


def fit_from_store(store: Any, handle_class: str, weights: dict[str, float], batch: str | None = None,
                   rounds: int = 1, source: str | None = None, facts: dict[str, Any] | None = None) -> GraspModel:
    """Fit to the store's attempts on ``handle_class`` (one batch, one sampling source, if given).

    The model's provenance says where it came from: the store, the batches, their seeds and detectors,
    the rollouts and weights (``facts`` adds to it).
    """
    attempts = store.attempts(handle_class, batch)
    if source is not None:
        attempts = [a for a in attempts if a.source == source]
    if not attempts:
        held = ", ".join(f"{name} ({n})" for name, n in sorted(store.classes().items())) or "nothing"
        raise InputError.at("--handle", f"the store holds no attempts on a {handle_class!r} handle"
                                        f"{' in this batch' if batch else ''}; it holds: {held}", line=0)
    rows = [r for r in store.rows(handle_class, batch) if source is None or r["source"] == source]
    detectors = sorted({a.detector for a in attempts if a.detector})
    seeds = sorted(r["seed"] for r in rows)
    facts = provenance(store=str(store.path), batches=sorted({r["batch"] for r in rows}),
                       seeds=[seeds[0], seeds[-1]] if seeds else None, rollouts=len(rows), attempts=len(attempts),
                       weighting=",".join(f"{w:g}" for w in weights.values()), rounds=rounds,
                       detectors=detectors or None, **(facts or {}))
    try:
        return grasp_model.fit(handle_class, attempts, weights, rounds=rounds, provenance=facts)
    except ValueError as exc:
        raise InputError.at("--weights", str(exc), line=0) from None


def train(store: Any, handle_class: str, out: Path, weights: dict[str, float], rounds: int = 1,
          load_tree: TreeLoader | None = None, batch_size: int = 25, seed: int = 0, workers: int = 1,
          scene_override: dict[str, Any] | None = None, progress: bool = True,
          report: Callable[[str], None] = print) -> GraspModel:
    """Fit, save to ``out``, and refine for ``rounds - 1`` more rounds; return the last model."""
    model = fit_from_store(store, handle_class, weights)
    grasp_model.save(model, out)
    report(_describe(model, 1, out))
    for round_number in range(2, rounds + 1):
        if load_tree is None:
            raise InputError.at("--rounds", "rounds after the first collect new episodes: give --tree", line=0)
        tree = load_tree({"model": str(out.resolve())})
        seeds = round_seeds(seed, batch_size, round_number)
        batch, _ = collect(tree, seeds, store, workers, scene_override, progress=progress,
                           batch=f"train-{handle_class}-round{round_number}-{seed}")
        if not any(a.source == "gaussian" for a in store.attempts(handle_class, batch)):
            raise InputError.at("--tree", f"{tree.path}: no episode of round {round_number} sampled the model; "
                                          "its sample_grasp must take `model: \"${model}\"` and the handle must "
                                          f"be a {handle_class}", line=0)
        model = fit_from_store(store, handle_class, weights, batch=batch, rounds=round_number, source="gaussian")
        grasp_model.save(model, out)
        report(_describe(model, round_number, out))
    return model


def next_training_seed(store: Any) -> int:
    """The first training seed after every training seed the store has run (0 for an empty store)."""
    used = [r["seed"] for r in store.rows() if split_of(r["seed"]) == Split.TRAINING]
    return max(used) + 1 if used else 0


def round_seeds(seed: int, batch_size: int, round_number: int) -> list[int]:
    """The seeds of a later training round: consecutive from ``seed``, round after round, all training seeds
    (InputError if a round would reach into the validation or test split)."""
    first = seed + (round_number - 2) * batch_size
    found = list(range(first, first + batch_size))
    if any(split_of(s) != Split.TRAINING for s in found):
        span = RANGES[Split.TRAINING]
        raise InputError.at("--seed", f"round {round_number} would run seeds {found[0]}..{found[-1]}, outside the "
                                      f"training seeds [{span.start}, {span.stop}) (validation and test scenes "
                                      "never train a model)", line=0)
    return found


def _describe(model: GraspModel, round_number: int, out: Path) -> str:
    mean = ", ".join(f"{100 * v:+.1f}" for v in model.mean)
    std = ", ".join(f"{100 * v:.1f}" for v in model.covariance.diagonal() ** 0.5)
    counts = ", ".join(f"{k} {n}" for k, n in model.outcomes.items())
    return (f"round {round_number}: {model.samples} attempts ({counts}) → mean ({mean}) cm, std ({std}) cm "
            f"in the handle frame; wrote {out}\n  {describe(model.provenance)}")
