"""Confidence intervals for success counts: the Wilson score interval (95 % by default)."""

from __future__ import annotations

import math

#: Two-sided 95 % normal quantile.
Z_95 = 1.959963984540054


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval ``(lo, hi)`` of a success probability, as fractions in [0, 1].

    ``successes`` of ``trials`` Bernoulli trials; ``trials`` = 0 gives the uninformative (0, 1).
    Unlike the normal approximation it stays inside [0, 1] and is not empty at 0 or n successes.
    """
    if trials < 0 or not 0 <= successes <= max(trials, 0):
        raise ValueError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    z2 = z * z
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials * trials)) / (1 + z2 / trials)
    return max(0.0, centre - half), min(1.0, centre + half)
