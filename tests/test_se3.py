"""seqspa.se3: the small 3-D helpers the loop calls every control period."""

from __future__ import annotations

import numpy as np

from seqspa.se3 import cross3


def test_cross3_is_numpys_cross_bit_for_bit() -> None:
    rng = np.random.default_rng(0)
    for scale in (1e-6, 1.0, 1e3):
        for _ in range(2000):
            a, b = scale * rng.normal(size=3), rng.normal(size=3)
            assert np.array_equal(cross3(a, b), np.cross(a, b))
    np.testing.assert_array_equal(cross3(np.array([1.0, 0, 0]), np.array([0, 1.0, 0])), [0.0, 0.0, 1.0])
