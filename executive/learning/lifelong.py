"""Lifelong learning: the robot refits where to grasp after every episode, from its own verdicts.

Use ``LifelongLearner`` around a run (``handlebt run TREE --learn STORE`` does): before each
episode the tree's ``model`` parameter names the learner's model file (absent at first, so the tree
samples uniformly); after it, the episode goes into the store and the W-MLE Gaussian is refitted on
every attempt the store holds for the handle class, each labelled with the **robot's own verdict**
(``judged``, from ``verify``: its senses), never the referee's. While evidence is thin the written
Gaussian is wider than the fit (standard deviations × ``1 + WIDEN / successes``), so the robot keeps
exploring; the spread narrows to the fit as successes accumulate.
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from handlebt.executive.learning.provenance import provenance
from handlebt.models import grasp_model
from handlebt.models.grasp_model import MIN_SAMPLES, MIN_WEIGHTED, WEIGHTINGS
from handlebt.models.task import Outcome

WIDEN = 4.0
"""How much wider than the fit the written Gaussian is with few successes: std × (1 + WIDEN / successes)."""


@dataclass
class Refit:
    """One refit after an episode: how many attempts and successes (by the robot's verdict) it used."""

    episode: int
    attempts: int
    successes: int
    scale: float
    mean: list[float]

    def to_json(self) -> dict[str, Any]:
        return {"episode": self.episode, "attempts": self.attempts, "successes": self.successes,
                "spread_scale": round(self.scale, 4), "mean": [round(v, 5) for v in self.mean]}


@dataclass
class LifelongLearner:
    """Refits ``model_path`` from ``store`` after each episode of a run (episodes go into ``batch``)."""

    store: Any
    model_path: Path
    batch: str
    weighting: str = "success_only"
    widen: float = WIDEN
    handle_class: str | None = None
    refits: list[Refit] = field(default_factory=list)
    labelled: int = 0
    correct: int = 0
    _attempts: list[Any] = field(default_factory=list, repr=False)  # every attempt on handle_class, store order
    _batches: set[str] = field(default_factory=set, repr=False)
    _episodes: int = 0  # rows of the store behind the attempts
    _cnn_files: dict[str, str] | None = field(default=None, repr=False)  # read once: the files this process loaded

    def _detectors(self, attempts: list[Any]) -> dict[str, Any]:
        """Which detectors looked for these attempts, and with the CNN the files this process loaded (hashed
        once, not at every refit)."""
        from handlebt.models.detector import loaded_files

        used = sorted({a.detector for a in attempts if a.detector})
        if "cnn" in used and self._cnn_files is None:
            self._cnn_files = loaded_files()
        return {"detectors": used or None, "detector_files": self._cnn_files if "cnn" in used else None}

    @property
    def overrides(self) -> dict[str, str]:
        """The tree parameters each episode runs with: the learner's model file."""
        return {"model": str(self.model_path)}

    def start(self) -> Refit | None:
        """Before the first episode: fit what the store already holds (a model file left from a store that
        can no longer support one is removed, so the tree samples uniformly)."""
        classes = Counter({name: n for name, n in self.store.classes().items() if name != "?"})
        if self.handle_class is None and classes:
            self.handle_class = classes.most_common(1)[0][0]
        if self.handle_class is not None:  # read once; each episode after adds its own attempts
            self._attempts = self.store.attempts(self.handle_class)
            rows = self.store.rows(self.handle_class)
            self._batches, self._episodes = {row["batch"] for row in rows}, len(rows)
        refit = self.refit(-1)
        if refit is None:
            self.model_path.unlink(missing_ok=True)
        return refit

    def learn(self, result: Any, tree: Any, episode: int) -> Refit | None:
        """Store the episode, score the robot's verdicts against the referee's, refit; the refit, or None while
        the store holds too little to fit (the tree then keeps sampling uniformly)."""
        self.store.add(result, tree, self.batch)
        grasps = [a for a in (result.report.grasps if result.report is not None else []) if a.position is not None]
        for attempt in grasps:
            self.labelled += 1
            self.correct += attempt.judged == attempt.outcome
        if self.handle_class is None and grasps and grasps[0].handle_class:
            self.handle_class = grasps[0].handle_class  # an empty store: the first class the robot grasped
        mine = [a for a in grasps if a.handle_class == self.handle_class]
        self._attempts += mine
        if mine:
            self._batches.add(self.batch)
            self._episodes += 1
        return self.refit(episode)

    def refit(self, episode: int) -> Refit | None:
        """Fit every attempt the store holds on the handle class, by the robot's verdicts; None if too few."""
        attempts = self._attempts
        if not attempts:
            return None
        successes = sum(a.judged == Outcome.GRASP_PULL for a in attempts)
        if len(attempts) < MIN_SAMPLES or successes < MIN_WEIGHTED:
            return None
        model = grasp_model.fit(self.handle_class, attempts, WEIGHTINGS[self.weighting], labels="judged",  # type: ignore[arg-type]
                                rounds=len(self.refits) + 1)
        scale = 1.0 + self.widen / successes
        model = dataclasses.replace(
            model, covariance=scale**2 * model.covariance,
            provenance=provenance(store=str(self.store.path), batches=sorted(self._batches), rollouts=self._episodes,
                                  attempts=len(attempts), weighting=self.weighting, labels="judged",
                                  spread_scale=round(scale, 4), **self._detectors(attempts)))
        grasp_model.save(model, self.model_path)
        refit = Refit(episode, len(attempts), successes, scale, [float(v) for v in model.mean])
        self.refits.append(refit)
        return refit

    @property
    def label_accuracy(self) -> float | None:
        """How often the robot's verdict was the referee's, over every attempt of the run."""
        return round(self.correct / self.labelled, 4) if self.labelled else None

    def to_json(self) -> dict[str, Any]:
        return {"model": str(self.model_path), "store": str(self.store.path), "batch": self.batch,
                "handle_class": self.handle_class, "weighting": self.weighting, "labels": "judged",
                "refits": [r.to_json() for r in self.refits], "label_accuracy": self.label_accuracy}
