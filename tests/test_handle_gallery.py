"""A developer renders labelled frames of random handles for a detector: labels match, seeds reproduce."""

from __future__ import annotations

import collections

import numpy as np

from handlebt.sim.handle_gallery import CLASSES, render_frames


def test_frames_are_labelled_from_the_mask_and_reproduce_by_seed():
    frames = list(render_frames(seed=11, count=30))
    seen = collections.Counter(int(k) for frame in frames for k in frame.classes)
    assert set(seen) == set(range(len(CLASSES)))  # every class of the paper appears
    for frame in frames:
        assert frame.rgb.shape == (240, 320, 3) and frame.depth.shape == (240, 320)
        assert len(frame.boxes) == len(frame.classes)
        to_camera = np.linalg.inv(frame.frame.camera_to_world)
        for (x0, y0, x1, y1), centre in zip(frame.boxes, frame.centres, strict=True):
            assert 0 <= x0 < x1 <= 320 and 0 <= y0 < y1 <= 240
            assert np.ptp(frame.rgb[int(y0):int(y1), int(x0):int(x1)]) > 0  # something is drawn in the box
            u, v, w = frame.frame.intrinsics @ (to_camera @ [*centre, 1.0])[:3]
            if x0 > 0 and x1 < 320 and y0 > 0 and y1 < 240:  # wholly in view: its centre projects inside
                assert x0 - 0.5 <= u / w <= x1 - 0.5 and y0 - 0.5 <= v / w <= y1 - 0.5
    again = list(render_frames(seed=11, count=3))
    for a, b in zip(frames[:3], again, strict=True):
        assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.boxes, b.boxes)
    other = next(render_frames(seed=12, count=1))
    assert not np.array_equal(other.rgb, frames[0].rgb)
