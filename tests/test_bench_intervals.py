"""The Wilson interval of the campaign report, against scipy's independent implementation."""

from __future__ import annotations

import pytest
from scipy.stats import binomtest

from seqspa.bench.intervals import wilson_interval


@pytest.mark.parametrize(
    "successes,n", [(0, 1), (1, 1), (2, 3), (43, 50), (49, 50), (50, 50), (7, 200), (190, 200)]
)
def test_the_wilson_interval_matches_scipy_and_holds_the_rate(successes: int, n: int) -> None:
    low, high = wilson_interval(successes, n)
    reference = binomtest(successes, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert low == pytest.approx(reference.low, abs=1e-12)
    assert high == pytest.approx(reference.high, abs=1e-12)
    assert 0.0 <= low <= successes / n <= high <= 1.0
    # failures and successes swap the ends
    other_low, other_high = wilson_interval(n - successes, n)
    assert other_low == pytest.approx(1.0 - high, abs=1e-12)
    assert other_high == pytest.approx(1.0 - low, abs=1e-12)


def test_more_trials_narrow_the_interval_and_bad_counts_raise() -> None:
    widths = [h - lo for lo, h in (wilson_interval(round(0.9 * n), n) for n in (10, 50, 200, 1000))]
    assert widths == sorted(widths, reverse=True)
    for successes, n in [(0, 0), (-1, 5), (6, 5)]:
        with pytest.raises(ValueError, match="successes"):
            wilson_interval(successes, n)
