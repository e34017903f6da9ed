"""coal's distance results read in place: one flat view of Pinocchio's result vector.

``GeometryData.distanceResults`` is a ``std::vector`` of coal ``DistanceResult``: every pair's
result at a fixed stride in one block of memory, which ``computeDistance(s)`` overwrites in
place. Reading a field through the bindings costs 0.13 µs (``min_distance``) to 0.3 µs (a
witness point, as a new array) a pair, plus the Python loop; a jump of the configuration
measures all 51 pairs (about 8 µs of such reads) and a damper cycle reads the witness points of
every active pair (about 1.3 µs a pair). :func:`result_view` makes one read-only float64 view
of that block, and the compiled :func:`take_distances` and :func:`take_witnesses` copy the
same doubles out of it.

The view is made only once it is verified: the normals' addresses (eigenpy hands out views of
the C++ vectors) must be at one stride, and the signed distance [m], normal and both witness
points [m] read through the view must equal what the bindings return, for every pair, after a
measurement (so the values are real, not a default). Otherwise (another coal layout)
:func:`result_view` returns None and the callers keep the bindings. The view is valid while
the ``GeometryData`` lives and its pairs are not changed (the vector is never reallocated by a
query); its owner (:class:`.pair_queries.PairQueries`) holds both.
"""

from __future__ import annotations

import ctypes
from itertools import pairwise

import numpy as np

from .jit import kernel

#: doubles of one result read through the view: min_distance, normal (3), the points (2 × 3)
_FIELDS = 10


def _address(array: np.ndarray) -> int:
    return array.__array_interface__["data"][0]


def result_view(results: list) -> tuple[np.ndarray, int] | None:
    """``(view, stride)``: a read-only float64 array over ``results`` (coal ``DistanceResult``
    objects of one Pinocchio result vector) and the stride [doubles] between two results, pair
    i's signed distance at ``view[i * stride]``, its normal at ``+ 1 … 3``, witness points 1
    and 2 at ``+ 4 … 6`` and ``+ 7 … 9``; None where that layout does not hold (module
    docstring)."""
    if not results:
        return None
    normals = [r.normal for r in results]
    if any(n.base is not None or n.flags.owndata for n in normals):
        return None  # copies, not views of the results' memory
    addresses = [_address(n) for n in normals]
    stride = addresses[1] - addresses[0] if len(addresses) > 1 else 8 * _FIELDS
    if stride < 8 * _FIELDS or stride % 8 or any(b - a != stride for a, b in pairwise(addresses)):
        return None
    stride //= 8
    size = (len(results) - 1) * stride + _FIELDS
    view = np.ctypeslib.as_array((ctypes.c_double * size).from_address(addresses[0] - 8))
    view.flags.writeable = False
    for i, result in enumerate(results):
        fields = view[i * stride : i * stride + _FIELDS]
        expected = np.concatenate(
            (
                [result.min_distance],
                result.normal,
                result.getNearestPoint1(),
                result.getNearestPoint2(),
            )
        )
        if not np.array_equal(fields, expected):
            return None
    return view, stride


@kernel
def take_distances(view: np.ndarray, stride: int, pairs: np.ndarray, distances: np.ndarray) -> None:
    """``distances[p]`` = pair p's signed distance [m] in ``view`` (:func:`result_view`), for
    every p of ``pairs`` (indices)."""
    for i in range(pairs.shape[0]):
        p = pairs[i]
        distances[p] = view[p * stride]


@kernel
def take_witnesses(
    view: np.ndarray,
    stride: int,
    pairs: np.ndarray,
    static_second: np.ndarray,
    normals: np.ndarray,
    points: np.ndarray,
) -> None:
    """Row r of ``normals`` (rows, 3) = the normal of ``pairs[r]`` in ``view``
    (:func:`result_view`), rows 2r and 2r + 1 of ``points`` (2 rows, 3) its witness points
    [m] (the second only where ``static_second`` is False: that shape moves)."""
    for row in range(pairs.shape[0]):
        start = pairs[row] * stride
        for e in range(3):
            normals[row, e] = view[start + 1 + e]
            points[2 * row, e] = view[start + 4 + e]
        if not static_second[pairs[row]]:
            for e in range(3):
                points[2 * row + 1, e] = view[start + 7 + e]
