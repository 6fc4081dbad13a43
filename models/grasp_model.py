"""Where to grasp a handle: a 3D Gaussian over grasp positions in the handle's frame, fitted by W-MLE.

Use ``fit`` on past ``GraspAttempt`` s (the experience store has them) and
``save`` the result; ``sample_grasp: {model: PATH}`` then reads it (``handlebt.behaviours.model_files``,
which checks the file against the fields declared here) and draws from it with ``GraspModel.sample``.
The fit is the paper's Algorithm 1: each attempt counts with a weight by its outcome (``grasp+pull``
5, ``grasp`` 3, ``fail`` 1 by default), and the Gaussian is the exact weighted maximum-likelihood
estimate (weighted mean and covariance), which equals duplicating each sample weight-many times.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Iterable, Mapping
from dataclasses import MISSING, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from handlebt.models.task import GraspAttempt, Outcome

OUTCOMES = tuple(o.value for o in sorted(Outcome, key=lambda o: -o.level))
"""The outcome levels best first: the order weights are written in (``5,3,1``, the paper's)."""
FRAME = "handle"  # positions are in the handle frame: x out of the panel, y along the bar
FORMAT = "handlebt.grasp_model/1"

WEIGHTINGS: dict[str, dict[str, float]] = {  # weights of grasp+pull, grasp, fail
    "paper": dict(zip(OUTCOMES, (5.0, 3.0, 1.0), strict=True)),  # Algorithm 1
    "no_fail": dict(zip(OUTCOMES, (5.0, 3.0, 0.0), strict=True)),
    "success_only": dict(zip(OUTCOMES, (1.0, 0.0, 0.0), strict=True)),  # only what opened the handle
}
DEFAULT_FLOOR = 0.002  # m: no axis of the Gaussian narrower than this standard deviation
MIN_SAMPLES = 10  # attempts a model must be fitted on before sample_grasp trusts it
MIN_WEIGHTED = 3  # and at least this many with a positive weight


def _declared(doc: str, default: Any = MISSING, factory: Any = MISSING, **facts: Any) -> Any:
    """A field of the model file, declared once: the executive validates, lists and describes it from this."""
    return field(default=default, default_factory=factory, metadata={"doc": doc, **facts})


class ModelFileError(ValueError):
    """A model file's fields are each well-formed but do not make a model (``field`` names the culprit)."""

    def __init__(self, field_name: str, message: str):
        super().__init__(message)
        self.field = field_name


@dataclass
class GraspModel:
    """A fitted Gaussian over grasp positions (handle frame, metres) for one handle class.

    Its fields are the model file's (see ``save``); the metadata beside each says what the file
    may hold there.
    """

    handle_class: str = _declared("The handle class the model is for, e.g. horizontal_bar.")
    mean: np.ndarray = _declared("The Gaussian's mean, in the handle frame.", type="vec3", unit="m")
    covariance: np.ndarray = _declared("The Gaussian's covariance (symmetric positive definite).", type="matrix3",
                                       unit="m²")
    weights: dict[str, float] = _declared("The weight each outcome had in the fit.", type="mapping",
                                          keys=OUTCOMES, values="float", min=0.0)
    samples: int = _declared("How many attempts it was fitted on.", min=0)
    outcomes: dict[str, int] = _declared("How many of those attempts had each outcome.", type="mapping",
                                         keys=OUTCOMES, values="int", min=0)
    floor: float = _declared("No axis of the Gaussian is narrower than this standard deviation.", DEFAULT_FLOOR,
                             unit="m", min=0.0, max=0.999)
    fitted_at: str = _declared("When it was fitted (UTC, ISO 8601).", "")
    rounds: int = _declared("Fits it took: the first on the given attempts, each later one on fresh rollouts "
                            "that sampled the model before it.", 1, min=1)
    format: str = _declared("The file format.", FORMAT, choices=(FORMAT,))
    frame: str = _declared("The frame positions are in: the handle's (x out of the panel, y along the bar).",
                           FRAME, choices=(FRAME,))
    provenance: dict[str, Any] = _declared(
        "Where the model came from: handlebt's version and git commit, the command line, the seeds, store and "
        "batches, the detector, the rollouts it was fitted on, the weighting and rounds.", factory=dict,
        type="mapping")
    model_id: str = field(default="", compare=False)  # a digest of the file it was read from

    def __post_init__(self) -> None:
        self.mean = np.asarray(self.mean, dtype=float)
        self.covariance = np.asarray(self.covariance, dtype=float)
        if not self.handle_class:
            raise ModelFileError("handle_class", "handle_class must be a class name such as horizontal_bar")
        if (not np.allclose(self.covariance, self.covariance.T, atol=1e-12)
                or np.linalg.eigvalsh(self.covariance).min() <= 0):
            raise ModelFileError("covariance", "covariance must be symmetric positive definite")
        self.weights = {k: float(v) for k, v in self.weights.items()}

    def usable(self, min_samples: int = MIN_SAMPLES) -> tuple[bool, str]:
        """Whether there is enough data behind the fit; the reason when not."""
        weighted = sum(n for outcome, n in self.outcomes.items() if self.weights.get(outcome, 0) > 0)
        if self.samples < min_samples:
            return False, f"fitted on {self.samples} attempts, fewer than {min_samples}"
        if weighted < min(MIN_WEIGHTED, min_samples):
            return False, f"fitted with only {weighted} attempts of positive weight"
        return True, ""

    def sample(self, rng: np.random.Generator, bounds: np.ndarray, spread: float = 1.0, tries: int = 200) -> np.ndarray:
        """A position drawn from the Gaussian truncated to the box ``[-bounds, bounds]`` (handle frame).

        ``spread`` scales the standard deviations: 1 explores as fitted (training), below 1 exploits,
        sampling nearer the mean.
        """
        bounds = np.asarray(bounds, dtype=float)
        covariance = spread**2 * self.covariance
        for _ in range(tries):
            candidate = rng.multivariate_normal(self.mean, covariance)
            if np.all(np.abs(candidate) <= bounds):
                return candidate
        return np.clip(self.mean, -bounds, bounds)  # the box and the Gaussian barely overlap

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "handle_class": self.handle_class,
            "frame": FRAME,
            "mean": [round(float(v), 6) for v in self.mean],
            "covariance": [[round(float(v), 9) for v in row] for row in self.covariance],
            "weights": dict(self.weights),
            "samples": int(self.samples),
            "outcomes": {k: int(self.outcomes.get(k, 0)) for k in OUTCOMES},
            "floor": float(self.floor),
            "rounds": int(self.rounds),
            "fitted_at": self.fitted_at,
            "provenance": dict(self.provenance),
        }


def weighted_mle(positions: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The exact weighted ML estimate of a Gaussian: weighted mean and (biased, 1/W) covariance."""
    positions = np.asarray(positions, dtype=float)
    weights = np.asarray(weights, dtype=float)
    total = weights.sum()
    if total <= 0:
        raise ValueError("every sample has weight 0: nothing to fit")
    mean = weights @ positions / total
    centred = positions - mean
    covariance = (weights[:, None] * centred).T @ centred / total
    return mean, covariance


def floor_covariance(covariance: np.ndarray, floor: float) -> np.ndarray:
    """The covariance with every eigenvalue raised to at least ``floor``² (it never collapses)."""
    values, vectors = np.linalg.eigh((covariance + covariance.T) / 2)
    values = np.maximum(values, floor**2)
    return (vectors * values) @ vectors.T


def parse_weights(text: str) -> dict[str, float]:
    """``5,3,1`` (grasp+pull, grasp, fail) or a weighting's name (``paper``, ``no_fail``, ``success_only``)."""
    if text in WEIGHTINGS:
        return dict(WEIGHTINGS[text])
    parts = text.split(",")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(values) != 3 or any(not np.isfinite(v) or v < 0 for v in values) or values[0] <= 0:
        raise ValueError(f"expected three weights for grasp+pull,grasp,fail such as 5,3,1 (the first "
                         f"positive, none negative) or one of {', '.join(WEIGHTINGS)}; got {text!r}")
    return dict(zip(OUTCOMES, values, strict=True))


def fit(handle_class: str, attempts: Iterable[GraspAttempt], weights: Mapping[str, float] | None = None,
        floor: float = DEFAULT_FLOOR, rounds: int = 1, labels: str = "outcome",
        provenance: Mapping[str, Any] | None = None) -> GraspModel:
    """Fit the W-MLE Gaussian to scored attempts (their ``position`` in the handle frame and ``outcome``).

    ``labels``: ``outcome`` (the referee's score, for experiments) or ``judged`` (the robot's own
    verdict, what a robot learning on its own has).
    """
    if labels not in ("outcome", "judged"):
        raise ValueError(f"labels must be outcome or judged, not {labels!r}")
    weights = dict(weights or WEIGHTINGS["paper"])
    positions, outcomes = [], []
    for attempt in attempts:
        positions.append([float(v) for v in attempt.position])
        outcomes.append(str(Outcome(getattr(attempt, labels))))
    if not positions:
        raise ValueError(f"no attempts on a {handle_class!r} handle to fit")
    w = np.array([weights.get(o, 0.0) for o in outcomes])
    if w.sum() <= 0:
        raise ValueError(f"none of the {len(outcomes)} attempts has a positive weight with weights {weights}")
    mean, covariance = weighted_mle(np.array(positions), w)
    counts = {k: outcomes.count(k) for k in OUTCOMES}
    stamp = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    return GraspModel(handle_class, mean, floor_covariance(covariance, floor), weights, len(outcomes), counts,
                      floor, stamp, rounds, provenance=dict(provenance or {}))


def cem_fit(handle_class: str, attempts: Iterable[GraspAttempt], elite_fraction: float = 0.2,
            previous: GraspModel | None = None, smoothing: float = 0.7, floor: float = DEFAULT_FLOOR,
            provenance: Mapping[str, Any] | None = None) -> GraspModel:
    """One step of the cross-entropy method: the Gaussian of the best ``elite_fraction`` of ``attempts``
    (ranked by outcome, best first; ties in the order given), blended with ``previous`` by ``smoothing``
    (mean and covariance: ``smoothing`` × the elites' + (1 − ``smoothing``) × the previous), a baseline
    beside the W-MLE fits."""
    if not 0 < elite_fraction <= 1 or not 0 < smoothing <= 1:
        raise ValueError("elite_fraction and smoothing must be in (0, 1]")
    attempts = list(attempts)
    if not attempts:
        raise ValueError(f"no attempts on a {handle_class!r} handle to fit")
    ranked = sorted(attempts, key=lambda a: -Outcome(a.outcome).level)
    elites = ranked[:max(2, round(elite_fraction * len(ranked)))]
    mean, covariance = weighted_mle(np.array([a.position for a in elites], dtype=float), np.ones(len(elites)))
    if previous is not None:
        mean = smoothing * mean + (1 - smoothing) * previous.mean
        covariance = smoothing * covariance + (1 - smoothing) * previous.covariance
    outcomes = [str(Outcome(a.outcome)) for a in attempts]
    counts = {k: outcomes.count(k) for k in OUTCOMES}
    stamp = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    return GraspModel(handle_class, mean, floor_covariance(covariance, floor), dict.fromkeys(OUTCOMES, 1.0),
                      len(attempts), counts, floor, stamp, (previous.rounds + 1) if previous else 1,
                      provenance=dict(provenance or {}))


def save(model: GraspModel, path: str | Path) -> None:
    """Write the model as a small YAML file (atomically: a reader never sees half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = ("# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by "
            "handlebt.\n" + yaml.safe_dump(model.to_dict(), sort_keys=False, default_flow_style=None))
    partial = path.with_name(path.name + ".partial")
    partial.write_text(text, encoding="utf-8")
    partial.replace(path)
