"""Confidence intervals of benchmark summaries: how sure a success rate or a median is.

- :func:`wilson_interval`: the Wilson score interval of a binomial proportion (Wilson,
  1927), which stays inside [0, 1] and is sensible for 0 or n successes, unlike the normal
  approximation that small benchmarks make useless.
- :func:`bootstrap_median_interval`: the percentile bootstrap interval of a median
  (Efron, 1979), from a seeded generator, so a summary is the same every time it is made.
"""

from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile: a two-sided 95 % interval
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """(low, high) of the success rate ``successes / n``; (nan, nan) when ``n`` is 0."""
    if n <= 0:
        return float("nan"), float("nan")
    p = successes / n
    scale = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / scale
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / scale
    return max(0.0, centre - half), min(1.0, centre + half)


def bootstrap_median_interval(values, level: float = 0.95, resamples: int = BOOTSTRAP_RESAMPLES,
                              seed: int = BOOTSTRAP_SEED) -> tuple[float, float]:
    """(low, high) of the median of ``values`` by the percentile bootstrap with ``resamples``
    resamples drawn from ``numpy.random.default_rng(seed)``; (nan, nan) when empty."""
    x = np.asarray(list(values), dtype=float)
    if x.size == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    medians = np.median(x[rng.integers(0, x.size, (resamples, x.size))], axis=1)
    tail = 100 * (1 - level) / 2
    low, high = np.percentile(medians, [tail, 100 - tail])
    return float(low), float(high)
