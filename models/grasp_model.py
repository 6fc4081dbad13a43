"""Where to grasp a handle: a 3D Gaussian over grasp positions in the handle's frame, fitted by W-MLE.

Use :func:`fit` on the positions and outcomes of past attempts (the experience store has them) and
:func:`save` the result; ``sample_grasp: {model: PATH}`` then draws from it with :meth:`GraspModel.sample`.
The fit is the paper's Algorithm 1: each attempt counts with a weight by its outcome (``grasp+pull``
5, ``grasp`` 3, ``fail`` 1 by default), and the Gaussian is the exact weighted maximum-likelihood
estimate (weighted mean and covariance), which equals duplicating each sample weight-many times.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from executive.diagnostics import InputError
from executive.yaml_source import YNode, load_yaml_file

OUTCOMES = ("grasp+pull", "grasp", "fail")
FRAME = "handle"  # positions are in the handle frame: x out of the panel, y along the bar
FORMAT = "handlebt.grasp_model/1"

WEIGHTINGS: dict[str, dict[str, float]] = {
    "paper": {"grasp+pull": 5.0, "grasp": 3.0, "fail": 1.0},  # Algorithm 1
    "no_fail": {"grasp+pull": 5.0, "grasp": 3.0, "fail": 0.0},
    "success_only": {"grasp+pull": 1.0, "grasp": 0.0, "fail": 0.0},  # only what opened the handle
}
DEFAULT_FLOOR = 0.002  # m: no axis of the Gaussian narrower than this standard deviation
MIN_SAMPLES = 10  # attempts a model must be fitted on before sample_grasp trusts it
MIN_WEIGHTED = 3  # and at least this many with a positive weight


@dataclass
class GraspModel:
    """A fitted Gaussian over grasp positions (handle frame, metres) for one handle class."""

    handle_class: str
    mean: np.ndarray
    covariance: np.ndarray
    weights: dict[str, float]
    samples: int
    outcomes: dict[str, int]
    floor: float = DEFAULT_FLOOR
    fitted_at: str = ""
    rounds: int = 1
    model_id: str = field(default="", compare=False)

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


def fit(handle_class: str, attempts: Iterable[Mapping[str, Any]], weights: Mapping[str, float] | None = None,
        floor: float = DEFAULT_FLOOR, rounds: int = 1) -> GraspModel:
    """Fit the W-MLE Gaussian to attempts (each with ``position`` [x, y, z] and ``outcome``)."""
    weights = dict(weights or WEIGHTINGS["paper"])
    positions, outcomes = [], []
    for attempt in attempts:
        if attempt["outcome"] not in OUTCOMES:
            raise ValueError(f"unknown outcome {attempt['outcome']!r}; expected one of {', '.join(OUTCOMES)}")
        positions.append([float(v) for v in attempt["position"]])
        outcomes.append(attempt["outcome"])
    if not positions:
        raise ValueError(f"no attempts on a {handle_class!r} handle to fit")
    w = np.array([weights.get(o, 0.0) for o in outcomes])
    if w.sum() <= 0:
        raise ValueError(f"none of the {len(outcomes)} attempts has a positive weight with weights {weights}")
    mean, covariance = weighted_mle(np.array(positions), w)
    counts = {k: outcomes.count(k) for k in OUTCOMES}
    stamp = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    return GraspModel(handle_class, mean, floor_covariance(covariance, floor), weights, len(outcomes), counts,
                      floor, stamp, rounds)


def save(model: GraspModel, path: str | Path) -> None:
    """Write the model as a small YAML file (atomically: a reader never sees half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = ("# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by "
            "handlebt.\n" + yaml.safe_dump(model.to_dict(), sort_keys=False, default_flow_style=None))
    partial = path.with_name(path.name + ".partial")
    partial.write_text(text, encoding="utf-8")
    partial.replace(path)


def load(path: str | Path, display: str | None = None) -> GraspModel:
    """Read a model file; raise :class:`InputError` (``file:line:col``) when it is malformed."""
    display = display or str(path)
    doc = load_yaml_file(path, display)
    if doc is None or not doc.is_map:
        raise InputError.at(display, "a grasp model file is a mapping written by `handlebt train`")

    def field_of(key: str) -> YNode:
        if key not in doc.value:
            raise InputError.at(display, f"missing `{key}`; expected a file written by `handlebt train`")
        return doc.value[key]

    def wrong(node: YNode, message: str) -> InputError:
        return InputError.at(node.loc.file, message, node.loc.line, node.loc.column)

    fmt = field_of("format")
    if fmt.value != FORMAT:
        raise wrong(fmt, f"format is {fmt.value!r}; expected {FORMAT!r}")
    frame = field_of("frame")
    if frame.value != FRAME:
        raise wrong(frame, f"frame is {frame.value!r}; expected {FRAME!r} (positions in the handle frame)")
    cls = field_of("handle_class")
    if not isinstance(cls.value, str) or not cls.value:
        raise wrong(cls, "handle_class must be a class name such as horizontal_bar")
    mean_node = field_of("mean")
    mean = _numbers(mean_node.plain(), (3,))
    if mean is None:
        raise wrong(mean_node, "mean must be a list of three finite numbers (m)")
    cov_node = field_of("covariance")
    covariance = _numbers(cov_node.plain(), (3, 3))
    if covariance is None:
        raise wrong(cov_node, "covariance must be a 3×3 list of finite numbers (m²)")
    if not np.allclose(covariance, covariance.T, atol=1e-12) or np.linalg.eigvalsh(covariance).min() <= 0:
        raise wrong(cov_node, "covariance must be symmetric positive definite")
    weights_node = field_of("weights")
    weights = weights_node.plain()
    if (not isinstance(weights, dict) or set(weights) - set(OUTCOMES)
            or not all(isinstance(v, int | float) and not isinstance(v, bool) and v >= 0 for v in weights.values())):
        raise wrong(weights_node, f"weights must map {', '.join(OUTCOMES)} to non-negative numbers")
    samples_node = field_of("samples")
    if not isinstance(samples_node.value, int) or isinstance(samples_node.value, bool) or samples_node.value < 0:
        raise wrong(samples_node, "samples must be a non-negative integer")
    outcomes_node = field_of("outcomes")
    outcomes = outcomes_node.plain()
    if (not isinstance(outcomes, dict) or set(outcomes) - set(OUTCOMES)
            or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in outcomes.values())):
        raise wrong(outcomes_node, f"outcomes must map {', '.join(OUTCOMES)} to counts")
    floor, rounds, fitted_at = DEFAULT_FLOOR, 1, ""
    if "floor" in doc.value:
        node = doc.value["floor"]
        if not _is_number(node.value) or not 0 <= node.value < 1:
            raise wrong(node, "floor must be a standard deviation in metres, in [0, 1)")
        floor = float(node.value)
    if "rounds" in doc.value:
        node = doc.value["rounds"]
        if not isinstance(node.value, int) or isinstance(node.value, bool) or node.value < 1:
            raise wrong(node, "rounds must be a positive integer")
        rounds = node.value
    if "fitted_at" in doc.value:
        fitted_at = str(doc.value["fitted_at"].value)
    digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]
    return GraspModel(cls.value, mean, covariance, {k: float(v) for k, v in weights.items()}, samples_node.value,
                      outcomes, float(floor), str(fitted_at), int(rounds), digest)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and bool(np.isfinite(value))


def _numbers(value: Any, shape: tuple[int, ...]) -> np.ndarray | None:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if array.shape != shape or not np.all(np.isfinite(array)):
        return None
    if any(isinstance(v, bool) for v in np.asarray(value, dtype=object).ravel()):
        return None
    return array
