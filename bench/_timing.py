"""Small timing helpers shared by the benchmarks."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def sample_us(fn: Callable[[], object], n: int, warmup: int = 200) -> np.ndarray:
    """Call ``fn`` ``warmup`` times, then ``n`` times; return each call's duration [µs]."""
    for _ in range(warmup):
        fn()
    out = np.empty(n)
    clock = time.perf_counter_ns
    for i in range(n):
        start = clock()
        fn()
        out[i] = (clock() - start) / 1000.0
    return out


def percentiles(samples_us: np.ndarray) -> dict[str, float]:
    """Median, p99 and p99.9 of samples [µs], rounded."""
    p50, p99, p999 = np.percentile(samples_us, [50, 99, 99.9])
    return {
        "median": round(float(p50), 2),
        "p99": round(float(p99), 2),
        "p999": round(float(p999), 2),
    }
