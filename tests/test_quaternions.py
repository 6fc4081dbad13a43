"""The control loop's numpy quaternions turn things exactly as scipy's Rotation does."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from handlebt.models import quaternions


def _same_rotation(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.isclose(abs(a @ b), 1.0))  # q and -q are one rotation


def test_composing_inverting_rotating_and_interpolating_agree_with_scipy_on_random_rotations():
    rng = np.random.default_rng(0)
    for _ in range(200):
        a, b = Rotation.random(2, random_state=int(rng.integers(2**31))).as_quat()
        vector, rotvec, fraction = rng.normal(size=3), rng.normal(size=3), rng.random()
        scipy_a, scipy_b = Rotation.from_quat(a), Rotation.from_quat(b)
        assert _same_rotation(quaternions.multiply(a, b), (scipy_a * scipy_b).as_quat())
        assert np.allclose(quaternions.to_rotvec(quaternions.multiply(a, quaternions.inverse(b))),
                           (scipy_a * scipy_b.inv()).as_rotvec())
        assert np.allclose(quaternions.rotate(a, vector), scipy_a.apply(vector))
        assert np.allclose(quaternions.to_rotvec(quaternions.from_rotvec(rotvec)),
                           Rotation.from_rotvec(rotvec).as_rotvec())
        assert _same_rotation(quaternions.slerp(a, b, fraction),
                              Slerp([0, 1], Rotation.from_quat([a, b]))([fraction])[0].as_quat())


def test_no_turn_and_a_tiny_turn_are_exact():
    identity = np.array([0.0, 0.0, 0.0, 1.0])
    assert np.array_equal(quaternions.to_rotvec(identity), np.zeros(3))
    tiny = np.array([1e-9, 0.0, 0.0])
    assert np.allclose(quaternions.to_rotvec(quaternions.from_rotvec(tiny)), tiny, atol=1e-15)
    assert np.allclose(quaternions.slerp(identity, identity, 0.5), identity)


def test_a_vector_length_is_numpys_norm_bit_for_bit():
    # the IK measures its errors with it: any other rounding would change every episode
    rng = np.random.default_rng(4)
    for size in (3, 4, 6):
        vectors = rng.normal(size=(1000, size)) * 10.0 ** rng.uniform(-6, 3, (1000, 1))  # mm errors to km
        for vector in vectors:
            assert quaternions.length(vector) == float(np.linalg.norm(vector))
    assert quaternions.length(np.array([0.0, 1.0, 2.0])[1:]) == float(np.linalg.norm([1.0, 2.0]))  # a view
