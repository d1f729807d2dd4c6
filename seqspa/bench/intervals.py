"""Confidence intervals of success rates (the campaign report's and the README's tables)."""

from __future__ import annotations

import math

__all__ = ["Z95", "wilson_interval"]

Z95 = 1.959963984540054
"""The standard normal quantile of 0.975 (a two-sided 95 % interval)."""


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (low, high) of a success rate, as fractions in [0, 1], for
    ``successes`` of ``n`` Bernoulli trials; ``z`` the normal quantile (default 95 %, two-sided).

    Unlike the normal (Wald) interval it stays inside [0, 1] and does not collapse to a point at 0 or
    n successes: 50 of 50 gives [0.929, 1]. Raises ValueError for n < 1 or successes outside [0, n].
    """
    if n < 1 or not 0 <= successes <= n:
        raise ValueError(f"need n >= 1 and 0 <= successes <= n, got {successes} of {n}")
    p = successes / n
    z2 = z * z
    center = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return max(0.0, center - half), min(1.0, center + half)
